// Crossing order: earliest_free_entry against a candidate-enumeration reference, and
// choose_crossing_order against a brute force over all permutations written here.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "coopnav/priority/crossing_order.hpp"

namespace coopnav::priority::test
{
namespace
{

constexpr double kTol = 1e-9;

// ---- reference ------------------------------------------------------------------------

// [t - gap, t + duration + gap] meets none of `busy` (touching allowed, within kTol).
bool window_free(double t, double duration, const std::vector<Interval> & busy, double gap)
{
  for (const auto & b : busy) {
    const bool before = t + duration + gap <= b.begin_s + kTol;
    const bool after = t - gap >= b.end_s - kTol;
    if (!before && !after) {
      return false;
    }
  }
  return true;
}

// The earliest feasible start is t_min or right after some interval (end + gap): try them all.
double reference_earliest(double t_min, double duration, const std::vector<Interval> & busy,
                          double gap)
{
  std::vector<double> candidates{t_min};
  for (const auto & b : busy) {
    if (b.end_s + gap > t_min) {
      candidates.push_back(b.end_s + gap);
    }
  }
  double best = std::numeric_limits<double>::infinity();
  for (const double t : candidates) {
    if (t < best && window_free(t, duration, busy, gap)) {
      best = t;
    }
  }
  return best;
}

struct RefPlan
{
  double cost{std::numeric_limits<double>::infinity()};
  std::vector<std::uint32_t> ids;  // agents only, in crossing order
};

// Cost of letting the agents through in `order` (indices into agents) after the dynamic
// obstacles, per the header: each takes the earliest free entry >= t_free, a delayed one
// (later than t_free + tolerance) needs the crossing-from-rest time.
RefPlan reference_order(const std::vector<Candidate> & agents, const std::vector<Candidate> & dos,
                        const std::vector<std::size_t> & order, std::vector<Interval> busy,
                        const Params & p)
{
  double max_t = -std::numeric_limits<double>::infinity();
  for (const auto & d : dos) {
    busy.push_back({d.t_free_s, d.t_free_s + d.cross_free_s});
    max_t = std::max(max_t, d.t_free_s + d.cross_free_s + d.rest_s);
  }
  int chi = 0;
  RefPlan plan;
  for (const std::size_t i : order) {
    const Candidate & c = agents[i];
    double entry = reference_earliest(c.t_free_s, c.cross_free_s, busy, p.gap_s);
    double cross = c.cross_free_s;
    if (entry > c.t_free_s + p.delay_tolerance_s) {
      entry = reference_earliest(c.t_free_s, c.cross_from_rest_s, busy, p.gap_s);
      cross = c.cross_from_rest_s;
      ++chi;
    }
    busy.push_back({entry, entry + cross});
    max_t = std::max(max_t, entry + cross + c.rest_s);
    plan.ids.push_back(c.id);
  }
  plan.cost = p.gamma1 * max_t + p.gamma2 * chi;
  return plan;
}

struct BruteForce
{
  double min_cost{std::numeric_limits<double>::infinity()};
  std::vector<std::uint32_t> first_min_ids;  // lexicographically smallest id order at the min
  std::size_t orders{0};
};

BruteForce brute_force(const std::vector<Candidate> & candidates,
                       const std::vector<Interval> & busy, const Params & p)
{
  std::vector<Candidate> agents, dos;
  for (const auto & c : candidates) {
    (c.dynamic_obstacle ? dos : agents).push_back(c);
  }
  std::sort(agents.begin(), agents.end(),
            [](const Candidate & a, const Candidate & b) { return a.id < b.id; });
  std::vector<std::size_t> order(agents.size());
  std::iota(order.begin(), order.end(), 0u);
  std::vector<RefPlan> plans;
  do {
    plans.push_back(reference_order(agents, dos, order, busy, p));
  } while (std::next_permutation(order.begin(), order.end()));
  BruteForce out;
  out.orders = plans.size();
  for (const auto & plan : plans) {
    out.min_cost = std::min(out.min_cost, plan.cost);
  }
  // Plans come in lexicographic id order: the first one at the minimum is the tie winner.
  for (const auto & plan : plans) {
    if (plan.cost <= out.min_cost + kTol) {
      out.first_min_ids = plan.ids;
      break;
    }
  }
  return out;
}

// ---- checks shared by the tests --------------------------------------------------------

const Candidate & find_candidate(const std::vector<Candidate> & cs, std::uint32_t id)
{
  for (const auto & c : cs) {
    if (c.id == id) {
      return c;
    }
  }
  ADD_FAILURE() << "slot for unknown id " << id;
  return cs.front();
}

// Slots of a decision: every candidate once, dynamic obstacles first at their free windows,
// agents at or after t_free, no two slots (nor a slot and a busy interval) closer than gap,
// the cost recomputed from the slots equal to the reported one.
void expect_valid_decision(const Decision & d, const std::vector<Candidate> & candidates,
                           const std::vector<Interval> & busy, const Params & p)
{
  ASSERT_EQ(d.slots.size(), candidates.size());
  std::set<std::uint32_t> seen;
  std::size_t dynamic_count = 0;
  for (const auto & c : candidates) {
    dynamic_count += c.dynamic_obstacle ? 1 : 0;
  }
  double max_t = -std::numeric_limits<double>::infinity();
  int chi = 0;
  for (std::size_t r = 0; r < d.slots.size(); ++r) {
    const SlotPlan & s = d.slots[r];
    EXPECT_EQ(s.rank, r);
    EXPECT_TRUE(seen.insert(s.id).second) << "id " << s.id << " twice";
    const Candidate & c = find_candidate(candidates, s.id);
    EXPECT_EQ(s.dynamic_obstacle, c.dynamic_obstacle) << s.id;
    EXPECT_EQ(s.dynamic_obstacle, r < dynamic_count) << "dynamic obstacles come first";
    if (c.dynamic_obstacle) {
      EXPECT_NEAR(s.t_entry_s, c.t_free_s, kTol);
      EXPECT_NEAR(s.t_exit_s, c.t_free_s + c.cross_free_s, kTol);
      EXPECT_FALSE(s.delayed);
    } else {
      EXPECT_GE(s.t_entry_s, c.t_free_s - kTol) << s.id;
      EXPECT_EQ(s.delayed, s.t_entry_s > c.t_free_s + p.delay_tolerance_s) << s.id;
      EXPECT_NEAR(s.t_exit_s - s.t_entry_s, s.delayed ? c.cross_from_rest_s : c.cross_free_s,
                  kTol)
        << s.id;
      for (const auto & b : busy) {
        EXPECT_TRUE(s.t_exit_s + p.gap_s <= b.begin_s + kTol ||
                    s.t_entry_s - p.gap_s >= b.end_s - kTol)
          << "agent " << s.id << " [" << s.t_entry_s << ", " << s.t_exit_s << "] vs busy ["
          << b.begin_s << ", " << b.end_s << "]";
      }
      for (std::size_t q = 0; q < d.slots.size(); ++q) {
        if (q == r) {
          continue;
        }
        const SlotPlan & o = d.slots[q];
        EXPECT_TRUE(s.t_exit_s + p.gap_s <= o.t_entry_s + kTol ||
                    o.t_exit_s + p.gap_s <= s.t_entry_s + kTol)
          << "agent " << s.id << " [" << s.t_entry_s << ", " << s.t_exit_s << "] vs "
          << o.id << " [" << o.t_entry_s << ", " << o.t_exit_s << "]";
      }
      chi += s.delayed ? 1 : 0;
    }
    max_t = std::max(max_t, s.t_exit_s + c.rest_s);
  }
  if (!candidates.empty()) {
    EXPECT_NEAR(d.cost, p.gamma1 * max_t + p.gamma2 * chi, 1e-9 * std::max(1.0, d.cost));
  }
}

std::vector<std::uint32_t> agent_ids(const Decision & d)
{
  std::vector<std::uint32_t> ids;
  for (const auto & s : d.slots) {
    if (!s.dynamic_obstacle) {
      ids.push_back(s.id);
    }
  }
  return ids;
}

Candidate agent(std::uint32_t id, double t_free, double cross, double from_rest, double rest)
{
  Candidate c;
  c.id = id;
  c.t_free_s = t_free;
  c.cross_free_s = cross;
  c.cross_from_rest_s = from_rest;
  c.rest_s = rest;
  return c;
}

Candidate dynamic_obstacle(std::uint32_t id, double t_free, double cross, double rest)
{
  Candidate c = agent(id, t_free, cross, cross + 1.0, rest);
  c.dynamic_obstacle = true;
  return c;
}

// ---- earliest_free_entry -----------------------------------------------------------------

TEST(PriorityEarliestFreeEntry, NothingBusy)
{
  EXPECT_DOUBLE_EQ(earliest_free_entry(3.25, 2.0, {}, 0.5), 3.25);
}

TEST(PriorityEarliestFreeEntry, IntervalFarEnoughAheadDoesNotDelay)
{
  // [0 - 0.5, 0 + 3 + 0.5] = [-0.5, 3.5] ends well before 10.
  EXPECT_DOUBLE_EQ(earliest_free_entry(0.0, 3.0, {{10.0, 12.0}}, 0.5), 0.0);
  // An interval entirely in the past is no obstacle either.
  EXPECT_DOUBLE_EQ(earliest_free_entry(5.0, 3.0, {{0.0, 1.0}}, 0.5), 5.0);
}

TEST(PriorityEarliestFreeEntry, OverlapPushesPastTheEndPlusGap)
{
  // [7.5, 11.5] meets [10, 12]: the entry moves to 12 + 0.5.
  EXPECT_NEAR(earliest_free_entry(8.0, 3.0, {{10.0, 12.0}}, 0.5), 12.5, kTol);
  // Starting inside the interval: the same.
  EXPECT_NEAR(earliest_free_entry(11.0, 3.0, {{10.0, 12.0}}, 0.5), 12.5, kTol);
  // The gap alone conflicts: from 12.3 the window [11.8, 13.8] still meets [10, 12].
  EXPECT_NEAR(earliest_free_entry(12.3, 1.0, {{10.0, 12.0}}, 0.5), 12.5, kTol);
}

TEST(PriorityEarliestFreeEntry, UsesAGapBetweenIntervalsOnlyWhenItFits)
{
  // After [0, 2] the entry is 2.5; [2, 6] (3 s + gaps) fits before 6.5 but not before 5.5.
  EXPECT_NEAR(earliest_free_entry(0.0, 3.0, {{0.0, 2.0}, {6.5, 10.0}}, 0.5), 2.5, kTol);
  EXPECT_NEAR(earliest_free_entry(0.0, 3.0, {{0.0, 2.0}, {5.5, 10.0}}, 0.5), 10.5, kTol);
}

TEST(PriorityEarliestFreeEntry, SeveralUnsortedIntervals)
{
  // From 1 (1 s long, 0.5 gap): [0.5, 2.5] meets [2, 4] -> 4.5; [4, 6] meets [4.6, 6] -> 6.5;
  // [6, 8] is clear of [20, 21].
  const std::vector<Interval> sorted{{2.0, 4.0}, {4.6, 6.0}, {20.0, 21.0}};
  const std::vector<Interval> unsorted{{20.0, 21.0}, {4.6, 6.0}, {2.0, 4.0}};
  EXPECT_NEAR(earliest_free_entry(1.0, 1.0, sorted, 0.5), 6.5, kTol);
  EXPECT_NEAR(earliest_free_entry(1.0, 1.0, unsorted, 0.5), 6.5, kTol);
  // A long interval that starts early and contains a later short one.
  const std::vector<Interval> nested{{3.0, 4.0}, {0.0, 10.0}};
  EXPECT_NEAR(earliest_free_entry(1.0, 1.0, nested, 0.5), 10.5, kTol);
}

TEST(PriorityEarliestFreeEntry, RandomIntervalsMatchReference)
{
  std::mt19937 rng(9001);
  std::uniform_real_distribution<double> start(0.0, 40.0);
  std::uniform_real_distribution<double> len(0.1, 6.0);
  std::uniform_real_distribution<double> gap_d(0.0, 1.0);
  std::uniform_int_distribution<int> count(0, 8);
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<Interval> busy;
    const int n = count(rng);
    for (int i = 0; i < n; ++i) {
      const double b = start(rng);
      busy.push_back({b, b + len(rng)});
    }
    const double t_min = start(rng);
    const double duration = len(rng);
    const double gap = gap_d(rng);
    const double got = earliest_free_entry(t_min, duration, busy, gap);
    EXPECT_GE(got, t_min);
    EXPECT_TRUE(window_free(got, duration, busy, gap)) << "trial " << trial;
    EXPECT_NEAR(got, reference_earliest(t_min, duration, busy, gap), kTol) << "trial " << trial;
  }
}

// ---- choose_crossing_order ---------------------------------------------------------------

TEST(PriorityCrossingOrder, HandComputedLaterArrivalWithLongRestGoesFirst)
{
  // A (id 1) is free at 0, B (id 2) at 0.5; each needs 2 s (3 s from rest); gap 0.5,
  // tolerance 0.2. B has 20 s still to drive, A none.
  //  A, B: A [0, 2]; B waits to 2.5 (> 0.7, delayed) and needs 3 s: [2.5, 5.5], T_B = 25.5.
  //        Upsilon = 25.5 + 1 = 26.5.
  //  B, A: B [0.5, 2.5], T_B = 22.5; A must start >= 3.0 (delayed): [3, 6], T_A = 6.
  //        Upsilon = 22.5 + 1 = 23.5  <- chosen.
  Params p;
  p.gamma1 = 1.0;
  p.gamma2 = 1.0;
  p.gap_s = 0.5;
  p.delay_tolerance_s = 0.2;
  const std::vector<Candidate> cs{agent(1, 0.0, 2.0, 3.0, 0.0), agent(2, 0.5, 2.0, 3.0, 20.0)};
  const Decision d = choose_crossing_order(cs, {}, p);
  ASSERT_EQ(d.slots.size(), 2u);
  EXPECT_EQ(d.slots[0].id, 2u);
  EXPECT_NEAR(d.slots[0].t_entry_s, 0.5, kTol);
  EXPECT_NEAR(d.slots[0].t_exit_s, 2.5, kTol);
  EXPECT_FALSE(d.slots[0].delayed);
  EXPECT_EQ(d.slots[1].id, 1u);
  EXPECT_NEAR(d.slots[1].t_entry_s, 3.0, kTol);
  EXPECT_NEAR(d.slots[1].t_exit_s, 6.0, kTol);
  EXPECT_TRUE(d.slots[1].delayed);
  EXPECT_NEAR(d.cost, 23.5, kTol);
  EXPECT_EQ(d.orders_evaluated, 2u);
  expect_valid_decision(d, cs, {}, p);
}

TEST(PriorityCrossingOrder, HandComputedEarlierArrivalGoesFirst)
{
  // Swap the rests: A (id 1) has 10 s left, B none.
  //  A, B: A [0, 2], T_A = 12; B [2.5, 5.5] delayed. Upsilon = 12 + 1 = 13  <- chosen.
  //  B, A: B [0.5, 2.5]; A [3, 6] delayed, T_A = 16. Upsilon = 17.
  Params p;
  p.gap_s = 0.5;
  p.delay_tolerance_s = 0.2;
  const std::vector<Candidate> cs{agent(2, 0.5, 2.0, 3.0, 0.0), agent(1, 0.0, 2.0, 3.0, 10.0)};
  const Decision d = choose_crossing_order(cs, {}, p);
  ASSERT_EQ(d.slots.size(), 2u);
  EXPECT_EQ(d.slots[0].id, 1u);
  EXPECT_NEAR(d.slots[0].t_entry_s, 0.0, kTol);
  EXPECT_EQ(d.slots[1].id, 2u);
  EXPECT_NEAR(d.slots[1].t_entry_s, 2.5, kTol);
  EXPECT_NEAR(d.slots[1].t_exit_s, 5.5, kTol);
  EXPECT_NEAR(d.cost, 13.0, kTol);
  expect_valid_decision(d, cs, {}, p);
}

TEST(PriorityCrossingOrder, AnAgentBehindAnotherNeverEntersBeforeIt)
{
  // The previous problem, with 1 queued behind 2 in its lane: A first is the cheaper order
  // (13 against 17) but would overtake, so B, A it is, with A after B's exit + gap.
  Params p;
  p.gap_s = 0.5;
  p.delay_tolerance_s = 0.2;
  Candidate a = agent(1, 0.0, 2.0, 3.0, 10.0);
  a.behind_id = 2;
  const std::vector<Candidate> cs{agent(2, 0.5, 2.0, 3.0, 0.0), a};
  const Decision d = choose_crossing_order(cs, {}, p);
  ASSERT_EQ(d.slots.size(), 2u);
  EXPECT_EQ(d.slots[0].id, 2u);
  EXPECT_EQ(d.slots[1].id, 1u);
  EXPECT_GE(d.slots[1].t_entry_s, d.slots[0].t_exit_s + p.gap_s - kTol);
  EXPECT_NEAR(d.cost, 17.0, kTol);
  EXPECT_EQ(d.orders_evaluated, 2u);
}

TEST(PriorityCrossingOrder, AQueueStaysInOrderAcrossThePermutedHead)
{
  // Only 2 permuted: 5 arrives first on its own, but it is behind 9, which would be in the
  // unpermuted tail by arrival. The queue 9 -> 5 still crosses in its order, every slot apart.
  Params p;
  p.max_permuted = 2;
  std::vector<Candidate> cs{agent(9, 3.0, 1.0, 2.0, 0.0), agent(5, 0.0, 1.0, 2.0, 0.0),
                            agent(7, 1.0, 1.0, 2.0, 0.0), agent(8, 2.0, 1.0, 2.0, 0.0)};
  cs[1].behind_id = 9;
  const Decision d = choose_crossing_order(cs, {}, p);
  const auto ids = agent_ids(d);
  ASSERT_EQ(ids.size(), 4u);
  const auto pos = [&](std::uint32_t id) { return std::find(ids.begin(), ids.end(), id) - ids.begin(); };
  EXPECT_LT(pos(9), pos(5));
  expect_valid_decision(d, cs, {}, p);
}

TEST(PriorityCrossingOrder, GammaTwoWeighsTheSlowedVehicles)
{
  // Two agents, both free at 0 and 2 s long: one of them is always delayed, so gamma2 only
  // shifts the cost: Upsilon = gamma1 * (2 + 0.5 + 3 + rest) + gamma2 * 1 for either order.
  Params p;
  p.gamma1 = 2.0;
  p.gamma2 = 7.0;
  p.gap_s = 0.5;
  const std::vector<Candidate> cs{agent(1, 0.0, 2.0, 3.0, 1.0), agent(2, 0.0, 2.0, 3.0, 1.0)};
  const Decision d = choose_crossing_order(cs, {}, p);
  // Equal cost: the lower id goes first; the second enters 2.5 and needs 3 s: T = 6.5.
  ASSERT_EQ(d.slots.size(), 2u);
  EXPECT_EQ(d.slots[0].id, 1u);
  EXPECT_NEAR(d.cost, 2.0 * 6.5 + 7.0 * 1.0, kTol);
}

TEST(PriorityCrossingOrder, DynamicObstaclesKeepTheirWindowsAndComeFirst)
{
  Params p;
  p.gap_s = 0.5;
  // The dynamic obstacles arrive after the agents could, yet they keep [1, 3] and [4, 5].
  const std::vector<Candidate> cs{agent(1, 0.0, 2.0, 3.0, 5.0), dynamic_obstacle(7, 1.0, 2.0, 4.0),
                                  agent(2, 0.2, 1.5, 2.5, 5.0), dynamic_obstacle(8, 4.0, 1.0, 0.0)};
  const std::vector<Interval> busy{{9.0, 10.0}};
  const Decision d = choose_crossing_order(cs, busy, p);
  ASSERT_EQ(d.slots.size(), 4u);
  EXPECT_EQ(d.slots[0].id, 7u);  // by arrival
  EXPECT_EQ(d.slots[1].id, 8u);
  EXPECT_NEAR(d.slots[0].t_entry_s, 1.0, kTol);
  EXPECT_NEAR(d.slots[0].t_exit_s, 3.0, kTol);
  EXPECT_NEAR(d.slots[1].t_entry_s, 4.0, kTol);
  EXPECT_NEAR(d.slots[1].t_exit_s, 5.0, kTol);
  EXPECT_EQ(d.orders_evaluated, 2u);  // only the agents are permuted
  // Agent 1 would need [-0.5, 2.5] (meets [1, 3]) and there is no room between 3.5 and
  // 4 - 0.5: the agents go later, clear of both windows and of [9, 10] by the gap.
  std::vector<Interval> all_busy = busy;
  all_busy.push_back({1.0, 3.0});
  all_busy.push_back({4.0, 5.0});
  expect_valid_decision(d, cs, all_busy, p);
  const auto bf = brute_force(cs, busy, p);
  EXPECT_NEAR(d.cost, bf.min_cost, kTol);
}

// A vehicle whose pass goes on into a region it cannot wait before (two crossroads 1.6 m
// apart, decided as one) carries when that region is taken: its own window avoids those
// times, the other vehicles' windows do not.
TEST(PriorityCrossingOrder, ACandidatesOwnBusyIntervalsHoldOnlyIt)
{
  Params p;
  p.gap_s = 0.5;
  p.delay_tolerance_s = 0.2;
  Candidate a = agent(1, 0.0, 2.0, 3.0, 0.0);
  a.busy_also = {{1.0, 4.0}};
  const Candidate b = agent(2, 1.0, 2.0, 3.0, 0.0);
  // Either order: 1 is clear of [1, 4] (and of 2's [1, 3]) from 4.5 only, delayed, so from
  // rest: [4.5, 7.5]; 2 keeps its free window [1, 3]. Upsilon = 7.5 + 1 = 8.5.
  const Decision d = choose_crossing_order({a, b}, {}, p);
  ASSERT_EQ(d.slots.size(), 2u);
  const auto & s1 = d.slots[0].id == 1u ? d.slots[0] : d.slots[1];
  const auto & s2 = d.slots[0].id == 2u ? d.slots[0] : d.slots[1];
  ASSERT_EQ(s1.id, 1u);
  ASSERT_EQ(s2.id, 2u);
  EXPECT_NEAR(s2.t_entry_s, 1.0, kTol);
  EXPECT_NEAR(s2.t_exit_s, 3.0, kTol);
  EXPECT_FALSE(s2.delayed);
  EXPECT_NEAR(s1.t_entry_s, 4.5, kTol);
  EXPECT_NEAR(s1.t_exit_s, 7.5, kTol);
  EXPECT_TRUE(s1.delayed);
  EXPECT_NEAR(d.cost, 8.5, kTol);
}

TEST(PriorityCrossingOrder, OnlyDynamicObstacles)
{
  Params p;
  const std::vector<Candidate> cs{dynamic_obstacle(4, 2.0, 1.0, 3.0), dynamic_obstacle(3, 1.0, 1.0, 0.0)};
  const Decision d = choose_crossing_order(cs, {}, p);
  ASSERT_EQ(d.slots.size(), 2u);
  EXPECT_EQ(d.slots[0].id, 3u);
  EXPECT_EQ(d.slots[1].id, 4u);
  EXPECT_NEAR(d.slots[1].t_entry_s, 2.0, kTol);
  EXPECT_NEAR(d.slots[1].t_exit_s, 3.0, kTol);
}

TEST(PriorityCrossingOrder, TiesPreferLowerIds)
{
  // Identical agents: every order costs the same, so the ids go in ascending order whatever
  // the input order.
  Params p;
  const std::vector<Candidate> cs{agent(9, 1.0, 2.0, 3.0, 4.0), agent(4, 1.0, 2.0, 3.0, 4.0),
                                  agent(6, 1.0, 2.0, 3.0, 4.0)};
  const Decision d = choose_crossing_order(cs, {}, p);
  EXPECT_EQ(agent_ids(d), (std::vector<std::uint32_t>{4, 6, 9}));
  expect_valid_decision(d, cs, {}, p);
}

TEST(PriorityCrossingOrder, OrdersEvaluatedIsKFactorial)
{
  Params p;
  p.max_permuted = 7;
  std::size_t factorial = 1;
  for (std::uint32_t k = 1; k <= 7; ++k) {
    factorial *= k;
    std::vector<Candidate> cs;
    for (std::uint32_t i = 0; i < k; ++i) {
      cs.push_back(agent(10 + i, 0.3 * i, 1.0 + 0.1 * i, 2.0, 3.0 - 0.2 * i));
    }
    cs.push_back(dynamic_obstacle(1, 0.5, 1.0, 0.0));  // not permuted
    const Decision d = choose_crossing_order(cs, {}, p);
    EXPECT_EQ(d.orders_evaluated, factorial) << k << " agents";
    expect_valid_decision(d, cs, {}, p);
  }
}

TEST(PriorityCrossingOrder, RandomProblemsMatchBruteForce)
{
  std::mt19937 rng(31337);
  std::uniform_real_distribution<double> t_free(0.0, 10.0);
  std::uniform_real_distribution<double> cross(0.5, 3.0);
  std::uniform_real_distribution<double> extra(0.0, 2.0);
  std::uniform_real_distribution<double> rest(0.0, 30.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> n_agents(1, 5);
  std::uniform_int_distribution<int> n_dos(0, 2);
  std::uniform_int_distribution<int> n_busy(0, 3);
  int differs_from_arrival_order = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Params p;
    p.gamma1 = 0.5 + 2.0 * unit(rng);
    p.gamma2 = 5.0 * unit(rng);
    p.gap_s = unit(rng);
    p.delay_tolerance_s = 0.5 * unit(rng);
    std::vector<Candidate> cs;
    std::vector<std::uint32_t> ids(20);
    std::iota(ids.begin(), ids.end(), 0u);
    std::shuffle(ids.begin(), ids.end(), rng);
    std::size_t next_id = 0;
    const int k = n_agents(rng);
    for (int i = 0; i < k; ++i) {
      const double c = cross(rng);
      cs.push_back(agent(ids[next_id++], t_free(rng), c, c + extra(rng), rest(rng)));
    }
    const int m = n_dos(rng);
    for (int i = 0; i < m; ++i) {
      cs.push_back(dynamic_obstacle(ids[next_id++], t_free(rng), cross(rng), rest(rng)));
    }
    std::shuffle(cs.begin(), cs.end(), rng);
    std::vector<Interval> busy;
    const int b = n_busy(rng);
    for (int i = 0; i < b; ++i) {
      const double s = t_free(rng);
      busy.push_back({s, s + cross(rng)});
    }

    const Decision d = choose_crossing_order(cs, busy, p);
    SCOPED_TRACE("trial " + std::to_string(trial));
    std::vector<Interval> all_busy = busy;
    for (const auto & c : cs) {
      if (c.dynamic_obstacle) {
        all_busy.push_back({c.t_free_s, c.t_free_s + c.cross_free_s});
      }
    }
    expect_valid_decision(d, cs, all_busy, p);
    const BruteForce bf = brute_force(cs, busy, p);
    EXPECT_EQ(d.orders_evaluated, bf.orders);
    EXPECT_NEAR(d.cost, bf.min_cost, 1e-9 * std::max(1.0, bf.min_cost));
    EXPECT_EQ(agent_ids(d), bf.first_min_ids);

    std::vector<Candidate> by_arrival;
    for (const auto & c : cs) {
      if (!c.dynamic_obstacle) {
        by_arrival.push_back(c);
      }
    }
    std::sort(by_arrival.begin(), by_arrival.end(),
              [](const Candidate & x, const Candidate & y) { return x.t_free_s < y.t_free_s; });
    std::vector<std::uint32_t> fifo;
    for (const auto & c : by_arrival) {
      fifo.push_back(c.id);
    }
    differs_from_arrival_order += agent_ids(d) != fifo ? 1 : 0;
  }
  // The test is only worth something if the optimum is often not first-come-first-served.
  EXPECT_GT(differs_from_arrival_order, 20);
}

TEST(PriorityCrossingOrder, MoreAgentsThanPermutedStillGetDisjointSlots)
{
  Params p;
  p.max_permuted = 3;
  p.gap_s = 0.4;
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> t_free(0.0, 8.0);
  std::uniform_real_distribution<double> cross(0.5, 2.5);
  std::vector<Candidate> cs;
  for (std::uint32_t i = 0; i < 10; ++i) {
    const double c = cross(rng);
    cs.push_back(agent(i, t_free(rng), c, c + 1.0, 3.0));
  }
  cs.push_back(dynamic_obstacle(50, 2.0, 1.5, 0.0));
  const std::vector<Interval> busy{{5.0, 6.0}};
  const Decision d = choose_crossing_order(cs, busy, p);
  EXPECT_EQ(d.orders_evaluated, 6u);  // 3!
  std::vector<Interval> all_busy = busy;
  all_busy.push_back({2.0, 3.5});
  expect_valid_decision(d, cs, all_busy, p);
  // The 7 agents that arrive last keep their arrival order behind the permuted ones.
  std::vector<Candidate> sorted(cs.begin(), cs.end() - 1);
  std::sort(sorted.begin(), sorted.end(),
            [](const Candidate & a, const Candidate & b) { return a.t_free_s < b.t_free_s; });
  const auto ids = agent_ids(d);
  ASSERT_EQ(ids.size(), 10u);
  for (std::size_t i = 3; i < 10; ++i) {
    EXPECT_EQ(ids[i], sorted[i].id) << "position " << i;
  }
  std::set<std::uint32_t> head(ids.begin(), ids.begin() + 3);
  EXPECT_EQ(head, (std::set<std::uint32_t>{sorted[0].id, sorted[1].id, sorted[2].id}));
}

}  // namespace
}  // namespace coopnav::priority::test
