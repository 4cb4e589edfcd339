#include "coopnav/priority/crossing_order.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>

namespace coopnav::priority
{

double earliest_free_entry(double t_min_s, double duration_s, const std::vector<Interval> & busy,
                           double gap_s)
{
  std::vector<Interval> sorted = busy;
  std::sort(sorted.begin(), sorted.end(),
            [](const Interval & a, const Interval & b) { return a.begin_s < b.begin_s; });
  double t = t_min_s;
  // One pass suffices: intervals are visited by start, and t only moves forward past them.
  for (const auto & b : sorted) {
    if (t + duration_s + gap_s <= b.begin_s) {
      break;
    }
    if (t - gap_s < b.end_s) {
      t = std::max(t, b.end_s + gap_s);
    }
  }
  return t;
}

namespace
{

struct Evaluation
{
  std::vector<SlotPlan> slots;
  double cost{std::numeric_limits<double>::infinity()};
};

Evaluation evaluate(const std::vector<const Candidate *> & sigma, std::vector<Interval> busy,
                    std::vector<SlotPlan> slots, double max_t, std::size_t chi,
                    const Params & params)
{
  std::map<std::uint32_t, double> exit_of;  // the agents of sigma placed so far
  for (const Candidate * c : sigma) {
    double t_min = c->t_free_s;
    if (c->behind_id) {
      const auto ahead = exit_of.find(*c->behind_id);
      if (ahead == exit_of.end()) {
        if (std::any_of(sigma.begin(), sigma.end(),
                        [&](const Candidate * o) { return o->id == *c->behind_id; })) {
          return {};  // it would overtake the car ahead of it: not an order at all
        }
      } else {
        t_min = std::max(t_min, ahead->second + params.gap_s);
      }
    }
    std::vector<Interval> joint;
    if (!c->busy_also.empty()) {
      joint = busy;
      joint.insert(joint.end(), c->busy_also.begin(), c->busy_also.end());
    }
    const std::vector<Interval> & taken = c->busy_also.empty() ? busy : joint;
    double entry = earliest_free_entry(t_min, c->cross_free_s, taken, params.gap_s);
    bool delayed = entry > c->t_free_s + params.delay_tolerance_s;
    if (delayed) {
      // A slowed vehicle may arrive from rest: reserve the longer crossing.
      entry = earliest_free_entry(t_min, c->cross_from_rest_s, taken, params.gap_s);
    }
    const double exit = entry + (delayed ? c->cross_from_rest_s : c->cross_free_s);
    busy.push_back({entry, exit});
    exit_of[c->id] = exit;
    slots.push_back({c->id, static_cast<std::uint32_t>(slots.size()), entry, exit, delayed, false});
    max_t = std::max(max_t, exit + c->rest_s);
    chi += delayed ? 1 : 0;
  }
  return {std::move(slots), params.gamma1 * max_t + params.gamma2 * static_cast<double>(chi)};
}

}  // namespace

Decision choose_crossing_order(const std::vector<Candidate> & candidates,
                               const std::vector<Interval> & busy, const Params & params)
{
  std::vector<const Candidate *> dynamic;
  std::vector<const Candidate *> agents;
  for (const auto & c : candidates) {
    (c.dynamic_obstacle ? dynamic : agents).push_back(&c);
  }
  auto by_arrival = [](const Candidate * a, const Candidate * b) {
    return a->t_free_s != b->t_free_s ? a->t_free_s < b->t_free_s : a->id < b->id;
  };
  std::sort(dynamic.begin(), dynamic.end(), by_arrival);
  std::sort(agents.begin(), agents.end(), by_arrival);
  // A car comes after the one it is behind in the arrival order too, so that the permuted
  // head never holds a car whose leader is left in the unpermuted tail.
  for (std::size_t moves = 0, i = 0; i < agents.size() && moves <= agents.size() * agents.size();) {
    const auto leader = !agents[i]->behind_id ? agents.end()
                        : std::find_if(agents.begin() + static_cast<long>(i) + 1, agents.end(),
                                       [&](const Candidate * o) { return o->id == *agents[i]->behind_id; });
    if (leader == agents.end()) {
      ++i;
      continue;
    }
    std::rotate(agents.begin() + static_cast<long>(i), agents.begin() + static_cast<long>(i) + 1,
                leader + 1);
    ++moves;
  }

  // Dynamic obstacles do not obey: their free windows are facts the agents plan around.
  std::vector<Interval> base_busy = busy;
  std::vector<SlotPlan> base_slots;
  double base_max_t = -std::numeric_limits<double>::infinity();
  for (const Candidate * c : dynamic) {
    const double exit = c->t_free_s + c->cross_free_s;
    base_busy.push_back({c->t_free_s, exit});
    base_slots.push_back({c->id, static_cast<std::uint32_t>(base_slots.size()), c->t_free_s,
                          exit, false, true});
    base_max_t = std::max(base_max_t, exit + c->rest_s);
  }

  const std::size_t k = std::min(agents.size(), params.max_permuted);
  std::vector<const Candidate *> head(agents.begin(), agents.begin() + static_cast<long>(k));
  const std::vector<const Candidate *> tail(agents.begin() + static_cast<long>(k), agents.end());
  // Permute ids in lexicographic order from the sorted-by-id head, so ties go to lower ids.
  std::sort(head.begin(), head.end(),
            [](const Candidate * a, const Candidate * b) { return a->id < b->id; });

  Decision best;
  best.cost = std::numeric_limits<double>::infinity();
  do {
    std::vector<const Candidate *> sigma = head;
    sigma.insert(sigma.end(), tail.begin(), tail.end());
    Evaluation e = evaluate(sigma, base_busy, base_slots, base_max_t, 0, params);
    ++best.orders_evaluated;
    if (e.cost < best.cost - 1e-9) {
      best.cost = e.cost;
      best.slots = std::move(e.slots);
    }
  } while (std::next_permutation(head.begin(), head.end(),
                                 [](const Candidate * a, const Candidate * b) {
                                   return a->id < b->id;
                                 }));
  if (agents.empty()) {
    best.slots = base_slots;
    best.cost = params.gamma1 * std::max(0.0, base_max_t);
  }
  return best;
}

}  // namespace coopnav::priority
