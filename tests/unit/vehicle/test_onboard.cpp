// Onboard stack without middleware on grid:3x3: an agent never enters a crossroad without a
// slot, uses a slot it is given, obeys its speed and acceleration bounds; a dynamic obstacle
// alone drives to its goal; orders are acknowledged once. The simulated car (Tiji-driven car
// model): whole trips on the built-in city and on Krems within every bound, close to the
// lane centre, steering in turns; a future slot met with fixed-t_g Tiji; the real pose
// published.
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "coopnav/core/angles.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/priority/travel_time.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/tiji/lane_exits.hpp"
#include "coopnav/vehicle/onboard.hpp"
#include "onboard_harness.hpp"
#include "shared_maps.hpp"
#include "wire_samples.hpp"

namespace coopnav::vehicle::test
{
namespace
{

using coopnav::testing::heartbeat;

constexpr double kDt = 0.05;

const map::CityMap & grid3()
{
  static const map::CityMap city = map::load_city("grid:3x3");
  return city;
}

std::vector<scenario::Trip> trips(std::uint64_t seed, double dynamic_ratio)
{
  scenario::ScenarioParams p;
  p.vehicles = 6;
  p.dynamic_ratio = dynamic_ratio;
  p.seed = seed;
  return scenario::make_trips(grid3(), p);
}

// Checks the bounds of every step: 0 <= v <= v_max and |dv/dt| <= a_max.
class BoundsChecker
{
public:
  BoundsChecker(double v_max, double a_max) : v_max_(v_max), a_max_(a_max) {}
  void after_step(const Onboard & car)
  {
    EXPECT_GE(car.v_mps(), 0.0);
    EXPECT_LE(car.v_mps(), v_max_ + 1e-9);
    if (last_v_) {
      EXPECT_LE(std::abs(car.v_mps() - *last_v_) / kDt, a_max_ + 1e-6);
    }
    EXPECT_GE(car.s_m(), last_s_ - 1e-9) << "never backwards";
    last_v_ = car.v_mps();
    last_s_ = car.s_m();
  }

private:
  double v_max_;
  double a_max_;
  std::optional<double> last_v_;
  double last_s_{-1e300};
};

wire::SlotAssignment assignment(std::uint32_t crossroad, std::uint32_t vehicle, double t_entry,
                                double t_exit, std::uint64_t order_seq = 1)
{
  wire::SlotAssignment a;
  a.crossroad_id = crossroad;
  a.owner_id = 0;
  a.order_seq = order_seq;
  a.stamp_s = 0.0;
  wire::Slot s;
  s.vehicle_id = vehicle;
  s.t_entry_s = t_entry;
  s.t_exit_s = t_exit;
  a.slots.push_back(s);
  return a;
}

// The state of vehicle 99 (an agent of the default size) at arc length s of `it`, at speed v.
wire::VehicleState agent_99_at(const map::Itinerary & it, double s, double v, double now,
                               std::uint64_t seq)
{
  const OnboardParams params;
  wire::VehicleState st;
  st.vehicle_id = 99;
  st.kind = wire::VehicleKind::KIND_AGENT;
  st.state = wire::LayerState::STATE_FREE;
  st.length_m = params.length_m;
  st.width_m = params.width_m;
  st.v_mps = v;
  st.seq = seq;
  st.stamp_s = now;
  st.x_m = it.position(s).x();
  st.y_m = it.position(s).y();
  st.theta_rad = it.heading_rad(s);
  st.s_m = s;
  return st;
}

wire::CoordinationOrder order(std::uint32_t crossroad, std::uint64_t seq,
                              std::vector<std::uint32_t> vehicles, std::uint32_t owner = 0)
{
  wire::CoordinationOrder o;
  o.crossroad_id = crossroad;
  o.owner_id = owner;
  o.order_seq = seq;
  o.stamp_s = 0.0;
  o.ack_deadline_s = 0.5;
  o.vehicles = std::move(vehicles);
  return o;
}

TEST(Onboard, AgentAloneStopsBeforeTheFirstCrossroad)
{
  const OnboardParams params;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    for (const auto & trip : trips(seed, 0.0)) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " vehicle " + std::to_string(trip.vehicle_id));
      ASSERT_FALSE(trip.dynamic_obstacle);
      Onboard car(grid3(), trip, params);
      own_all(car);
      ASSERT_FALSE(car.itinerary().crossroads().empty());
      const double entry = car.itinerary().crossroads().front().entry_s_m;
      BoundsChecker bounds(trip.v_max_mps, params.a_max_mps2);
      for (int k = 0; k < static_cast<int>(60.0 / kDt); ++k) {
        car.step(k * kDt, kDt);
        bounds.after_step(car);
        ASSERT_LT(car.s_m() + 0.5 * params.length_m, entry) << "entered at t = " << (k + 1) * kDt;
      }
      EXPECT_TRUE(car.departed());
      EXPECT_FALSE(car.ended());
      // It waits at the stop line, not somewhere far before it.
      EXPECT_NEAR(car.v_mps(), 0.0, 1e-9);
      const double front = car.s_m() + 0.5 * params.length_m;
      EXPECT_LE(front, entry - params.stop_margin_m + 0.05);
      EXPECT_GE(front, entry - params.stop_margin_m - 1.0);
      EXPECT_TRUE(car.take_releases().empty());
      EXPECT_EQ(car.counters().crossings, 0);
    }
  }
}

TEST(Onboard, AgentUsesItsSlotAndStopsAtTheNextCrossroad)
{
  const OnboardParams params;
  constexpr double kSlotEntry = 20.0;
  constexpr double kSlotExit = 35.0;
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    for (const auto & trip : trips(seed, 0.0)) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " vehicle " + std::to_string(trip.vehicle_id));
      Onboard car(grid3(), trip, params);
      own_all(car);
      const auto & passes = car.itinerary().crossroads();
      ASSERT_FALSE(passes.empty());
      const auto & first = passes.front();
      car.on_slots(assignment(first.node, trip.vehicle_id, kSlotEntry, kSlotExit, 7), 0.0);
      EXPECT_EQ(car.counters().slots, 1);
      const auto st = car.state_message(0.0);
      EXPECT_EQ(st.crossroad_id, first.node);  // it holds a slot there
      BoundsChecker bounds(trip.v_max_mps, params.a_max_mps2);
      std::optional<double> entered, cleared;
      std::vector<wire::Release> releases;
      for (int k = 0; k < static_cast<int>(60.0 / kDt); ++k) {
        const double now = k * kDt;
        car.step(now, kDt);
        bounds.after_step(car);
        const double front = car.s_m() + 0.5 * params.length_m;
        const double rear = car.s_m() - 0.5 * params.length_m;
        if (!entered && front > first.entry_s_m) {
          entered = now + kDt;
        }
        if (!cleared && rear > first.exit_s_m) {
          cleared = now + kDt;
        }
        if (passes.size() > 1) {
          ASSERT_LT(front, passes[1].entry_s_m) << "no slot for the second crossroad";
        }
        for (auto & r : car.take_releases()) {
          releases.push_back(r);
        }
      }
      ASSERT_TRUE(entered) << "never used its slot";
      ASSERT_TRUE(cleared);
      // Not before the slot opens. Onboard::may_enter admits an arrival predicted up to 0.1 s
      // early, and the crossing is seen one control step late: that much is tolerated here
      // (reported as a deviation from "enters only inside its slot").
      EXPECT_GE(*entered, kSlotEntry - 0.1 - kDt);
      EXPECT_LE(*entered, kSlotEntry + params.entry_slack_s + kDt);
      EXPECT_LE(*cleared, kSlotExit);
      // One Release once the rear is through, for the slot it was given.
      ASSERT_EQ(releases.size(), 1u);
      EXPECT_EQ(releases[0].vehicle_id, trip.vehicle_id);
      EXPECT_EQ(releases[0].crossroad_id, first.node);
      EXPECT_EQ(releases[0].owner_id, 0u);
      EXPECT_EQ(releases[0].order_seq, 7u);
      EXPECT_GE(releases[0].stamp_s, *cleared - kDt - 1e-9);
      EXPECT_EQ(car.counters().crossings, 1);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12);
}

TEST(Onboard, ACommittedCarHeldBeforeTheRegionPastItsSlotDoesNotEnterLate)
{
  // The soak collision of 2026-12-16 (Cyclone, faults): a car committed to its slot behind a
  // moving car, which then stood in the region; it waited 1 m before the entry until the slot
  // was long over and then, still committed, drove into the slot of a crossing car.
  const OnboardParams params;
  constexpr double kSlotEntry = 20.0;
  constexpr double kSlotExit = 35.0;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  own_all(car);
  const auto & first = car.itinerary().crossroads().front();
  car.on_slots(assignment(first.node, trip.vehicle_id, kSlotEntry, kSlotExit, 7), 0.0);
  // Vehicle 99 ahead in our lane at 2 m/s stops at t = 22 s with its rear 1.5 m into the
  // region, stands there until t = 50 s, then drives on.
  const double stand_s = first.entry_s_m + 1.5 + 0.5 * params.length_m;
  const auto leader_s = [&](double t) {
    return t < 22.0 ? stand_s - 2.0 * (22.0 - t) : stand_s + (t < 50.0 ? 0.0 : 5.0 * (t - 50.0));
  };
  const auto leader_v = [](double t) { return t < 22.0 ? 2.0 : (t < 50.0 ? 0.0 : 5.0); };
  ASSERT_GT(leader_s(0.0) - car.s_m(), 25.0) << "the leader must start well ahead";
  std::vector<wire::Release> releases;
  bool committed = false;
  for (int k = 0; k < static_cast<int>(70.0 / kDt); ++k) {
    const double now = k * kDt;
    car.on_state(agent_99_at(car.itinerary(), leader_s(now), leader_v(now), now,
                             static_cast<std::uint64_t>(k + 1)), now);
    car.step(now, kDt);
    committed = committed || car.counters().crossings > 0;
    const double front = car.s_m() + 0.5 * params.length_m;
    if (now > kSlotExit) {
      ASSERT_LE(front, first.entry_s_m) << "entered at t=" << now << " s, its slot ended at "
                                        << kSlotExit << " s";
    }
    for (auto & r : car.take_releases()) {
      releases.push_back(r);
    }
  }
  EXPECT_TRUE(committed) << "the case is a car that committed while the leader moved";
  ASSERT_EQ(releases.size(), 1u) << "the slot it cannot meet is given back";
  EXPECT_EQ(releases[0].order_seq, 7u);
  EXPECT_LT(releases[0].stamp_s, kSlotExit);
}

TEST(Onboard, SlotForSomebodyElseOrAnotherCrossroadIsNoSlot)
{
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  own_all(car);
  const auto & first = car.itinerary().crossroads().front();
  car.on_slots(assignment(first.node, trip.vehicle_id + 1, 10.0, 30.0), 0.0);
  std::uint32_t elsewhere = 0;
  std::set<std::uint32_t> on_route(trip.route.nodes.begin(), trip.route.nodes.end());
  while (on_route.count(elsewhere)) {
    ++elsewhere;
  }
  ASSERT_LT(elsewhere, grid3().tg().num_nodes());
  car.on_slots(assignment(elsewhere, trip.vehicle_id, 10.0, 30.0), 0.0);
  EXPECT_EQ(car.counters().slots, 0);
  for (int k = 0; k < static_cast<int>(40.0 / kDt); ++k) {
    car.step(k * kDt, kDt);
    ASSERT_LT(car.s_m() + 0.5 * params.length_m, first.entry_s_m);
  }
}

TEST(Onboard, DynamicObstacleAloneDrivesToItsGoal)
{
  const OnboardParams params;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    for (const auto & trip : trips(seed, 1.0)) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " vehicle " + std::to_string(trip.vehicle_id));
      ASSERT_TRUE(trip.dynamic_obstacle);
      Onboard car(grid3(), trip, params);
      own_all(car);
      EXPECT_TRUE(car.dynamic_obstacle());
      BoundsChecker bounds(trip.v_max_mps, params.a_max_mps2);
      int k = 0;
      for (; k < static_cast<int>(200.0 / kDt) && !car.ended(); ++k) {
        car.step(k * kDt, kDt);
        bounds.after_step(car);
      }
      ASSERT_TRUE(car.ended());
      EXPECT_GT(car.s_m(), car.itinerary().crossroads().back().exit_s_m);
      // It ends at the stop line of its last lane's crossroad, out of the sweeps there (it
      // arrives driving: up to one step's travel past it).
      const auto & last = car.itinerary().lanes().back();
      if (grid3().tg().node(grid3().tg().edge(last.tg_edge).to).is_crossroad()) {
        const double setback = grid3().crossroad_limits(last.tg_edge).stop_setback_m;
        EXPECT_GT(setback, 0.5);
        EXPECT_LE(car.s_m() + 0.5 * params.length_m, last.end_s_m - setback + trip.v_max_mps * kDt);
      }
      // Never faster than the free-flow profile from its departure.
      EXPECT_GE(car.arrival_s() - car.departure_s(), car.free_flow_s() - kDt);
      EXPECT_EQ(car.state_message(k * kDt).state, wire::LayerState::STATE_END);
      // Dynamic obstacles do not coordinate: no ACK, no slot taken.
      Onboard other(grid3(), trip, params);
      own_all(other);
      const auto node = other.itinerary().crossroads().front().node;
      EXPECT_FALSE(other.on_order(order(node, 1, {trip.vehicle_id}), 0.0));
      other.on_slots(assignment(node, trip.vehicle_id, 100.0, 110.0), 0.0);
      EXPECT_EQ(other.counters().slots, 0);
    }
  }
}

TEST(Onboard, OrdersAreAcknowledgedOncePerSeq)
{
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, OnboardParams{});
  own_all(car);
  const std::uint32_t node = car.itinerary().crossroads().front().node;
  const std::uint32_t me = trip.vehicle_id;

  const auto a = car.on_order(order(node, 5, {me + 1, me}), 1.5);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->vehicle_id, me);
  EXPECT_EQ(a->crossroad_id, node);
  EXPECT_EQ(a->owner_id, 0u);
  EXPECT_EQ(a->order_seq, 5u);
  EXPECT_DOUBLE_EQ(a->stamp_s, 1.5);
  EXPECT_TRUE(a->accepted);
  EXPECT_DOUBLE_EQ(a->s_m, car.s_m());
  EXPECT_EQ(car.state_message(1.5).state, wire::LayerState::STATE_COORDINATION_CROSSING);

  EXPECT_FALSE(car.on_order(order(node, 5, {me}), 1.6));  // repeat
  EXPECT_FALSE(car.on_order(order(node, 4, {me}), 1.7));  // stale
  EXPECT_FALSE(car.on_order(order(node, 9, {me + 1}), 1.8));  // not addressed to us
  std::set<std::uint32_t> on_route(trip.route.nodes.begin(), trip.route.nodes.end());
  std::uint32_t elsewhere = 0;
  while (on_route.count(elsewhere)) {
    ++elsewhere;
  }
  EXPECT_FALSE(car.on_order(order(elsewhere, 9, {me}), 1.8));  // not on our route
  const auto b = car.on_order(order(node, 6, {me}), 1.9);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->order_seq, 6u);
  EXPECT_EQ(car.counters().orders, 2);
  EXPECT_EQ(car.counters().acks, 2);
  EXPECT_EQ(car.counters().crossroads_ordered, 1);  // two orders, one crossroad
}

// Protocol invariant: orders and slot tables count only from the crossroad's current owner,
// as its heartbeats tell; before any heartbeat, nobody owns it.
TEST(Onboard, OrdersAndSlotsOnlyFromTheCrossroadsOwner)
{
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, OnboardParams{});
  const std::uint32_t node = car.itinerary().crossroads().front().node;
  const std::uint32_t me = trip.vehicle_id;
  EXPECT_FALSE(car.on_order(order(node, 1, {me}, 1), 0.5)) << "no heartbeat heard yet";
  ASSERT_TRUE(car.refused_order());
  EXPECT_EQ(car.refused_order()->order_seq, 1u);
  EXPECT_FALSE(car.refused_order()->claim) << "refused for want of any claim";
  car.on_slots(assignment(node, me, 10.0, 30.0), 0.5);
  EXPECT_EQ(car.counters().slots, 0);
  car.on_ownership(heartbeat(1, 1, 1.0, {node}, 2.0));
  EXPECT_FALSE(car.on_order(order(node, 2, {me}, 0), 1.1)) << "owner 0 does not own it";
  ASSERT_TRUE(car.refused_order() && car.refused_order()->claim);
  EXPECT_EQ(car.refused_order()->owner, 0u);
  EXPECT_EQ(car.refused_order()->claim->owner, 1u) << "refused: owner 1 holds it";
  auto from_other = assignment(node, me, 10.0, 30.0);
  from_other.owner_id = 0;
  car.on_slots(from_other, 1.1);
  EXPECT_EQ(car.counters().slots, 0);
  EXPECT_EQ(car.counters().orders_rejected, 2);
  EXPECT_EQ(car.counters().slot_tables_rejected, 2);
  const auto ack = car.on_order(order(node, 3, {me}, 1), 1.2);
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->owner_id, 1u);
  auto from_owner = assignment(node, me, 10.0, 30.0);
  from_owner.owner_id = 1;
  car.on_slots(from_owner, 1.2);
  EXPECT_EQ(car.counters().slots, 1);
  EXPECT_FALSE(car.on_order(order(node, 4, {me}, 1), 3.5)) << "the lease lapsed at 3 s";
  ASSERT_TRUE(car.refused_order() && car.refused_order()->claim);
  EXPECT_EQ(car.refused_order()->order_seq, 4u);
  EXPECT_DOUBLE_EQ(car.refused_order()->claim->expires_s, 3.0) << "refused: its own claim lapsed";
}

// A car near a crossroad whose owner's heartbeats do not list it among the vehicles it hears
// knows it cannot be ordered there (its process then makes its writers anew); listed, it is
// heard; a dynamic obstacle is ordered by nobody and watches nothing.
TEST(Onboard, KnowsWhenTheCrossroadsOwnerDoesNotHearIt)
{
  const OnboardParams params;
  auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  const auto & first = car.itinerary().crossroads().front();
  const std::uint32_t me = trip.vehicle_id;
  auto unlisted = heartbeat(0, 1, 0.0, {first.node}, 1e9);
  unlisted.heard = {me + 1};
  car.on_ownership(unlisted);
  EXPECT_FALSE(car.unheard_by_owner(0.0)) << "not departed: nothing published to be heard by";
  std::optional<double> first_unheard;
  double to_stop = 0.0;
  for (int k = 0; k < static_cast<int>(20.0 / kDt); ++k) {
    const double now = k * kDt;
    car.step(now, kDt);
    if (const auto u = car.unheard_by_owner(now + kDt)) {
      EXPECT_EQ(u->owner, 0u);
      EXPECT_EQ(u->crossroad, first.node);
      EXPECT_LT(u->to_stop_m, 80.0);
      if (!first_unheard) {
        first_unheard = u->since_s;
      }
      EXPECT_DOUBLE_EQ(u->since_s, *first_unheard) << "unheard since the first look, not since now";
      to_stop = u->to_stop_m;
    }
  }
  ASSERT_TRUE(first_unheard);
  EXPECT_LT(to_stop, 1.0) << "the car, never ordered, stands at the stop line";
  auto listed = heartbeat(0, 2, 20.0, {first.node}, 1e9);
  listed.heard = {me - 1, me, me + 1};
  car.on_ownership(listed);
  EXPECT_FALSE(car.unheard_by_owner(20.0));
  auto dropped = heartbeat(0, 3, 21.0, {first.node}, 1e9);
  car.on_ownership(dropped);
  const auto again = car.unheard_by_owner(21.0);
  ASSERT_TRUE(again);
  EXPECT_DOUBLE_EQ(again->since_s, 21.0);

  trip.dynamic_obstacle = true;
  Onboard obstacle(grid3(), trip, params);
  obstacle.on_ownership(unlisted);
  for (int k = 0; k < static_cast<int>(10.0 / kDt); ++k) {
    obstacle.step(k * kDt, kDt);
    EXPECT_FALSE(obstacle.unheard_by_owner((k + 1) * kDt));
  }
}

// A car near a crossroad that no heartbeat ever claimed (its ownership reader never matched
// that owner's writer) knows it too: owner kNone, so that its process makes that reader anew.
// The claim arriving ends it; a claim that lapsed is reported only five leases on.
TEST(Onboard, KnowsWhenNoOwnerClaimsTheCrossroadAhead)
{
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  const auto & first = car.itinerary().crossroads().front();
  std::optional<Onboard::Unheard> seen;
  for (int k = 0; k < static_cast<int>(20.0 / kDt); ++k) {
    car.step(k * kDt, kDt);
    if (const auto u = car.unheard_by_owner((k + 1) * kDt)) {
      if (!seen) {
        seen = u;
      }
      EXPECT_EQ(u->owner, coopnav::wire::kNone);
      EXPECT_EQ(u->crossroad, first.node);
      EXPECT_DOUBLE_EQ(u->since_s, seen->since_s);
    }
  }
  ASSERT_TRUE(seen) << "a departed car before an unclaimed crossroad";
  EXPECT_LT(seen->to_stop_m, 80.0);
  auto claim = heartbeat(0, 1, 20.0, {first.node}, 1e9);
  claim.heard = {trip.vehicle_id};
  car.on_ownership(claim);
  EXPECT_FALSE(car.unheard_by_owner(20.0)) << "claimed, and the owner hears us";

  // A claim that lapsed lately is an owner that stalled or a standby taking over; lapsed five
  // leases ago, it is a reader that lost the owner's writer, reported like no claim at all.
  constexpr double kLease = 4.0;
  ASSERT_LT(seen->since_s, 5.0 * kLease) << "near the stop line before the claim counts as lost";
  Onboard lapsed(grid3(), trip, params);
  auto last = heartbeat(0, 1, 0.0, {first.node}, kLease);  // lapses at t = 4 s
  last.heard = {trip.vehicle_id};
  lapsed.on_ownership(last);
  std::optional<double> reported_s;
  for (int k = 0; k < static_cast<int>(30.0 / kDt); ++k) {
    lapsed.step(k * kDt, kDt);
    const double now = (k + 1) * kDt;
    if (const auto u = lapsed.unheard_by_owner(now); u && !reported_s) {
      reported_s = now;
      EXPECT_EQ(u->owner, coopnav::wire::kNone);
      EXPECT_EQ(u->crossroad, first.node);
    }
  }
  ASSERT_TRUE(reported_s) << "a claim lapsed 26 s ago";
  EXPECT_NEAR(*reported_s, kLease + 5.0 * kLease, kDt + 1e-9) << "five leases after it lapsed";
}

// A slot table older than the one taken (late or reordered), or one with an impossible slot,
// changes nothing: the car enters in the slot of the newest sane table, never before.
TEST(Onboard, StaleOrImpossibleSlotTablesAreIgnored)
{
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  own_all(car);
  const auto & first = car.itinerary().crossroads().front();
  const std::uint32_t me = trip.vehicle_id;
  auto newer = assignment(first.node, me, 25.0, 40.0, 8);
  newer.stamp_s = 0.2;
  car.on_slots(newer, 0.2);
  auto older = assignment(first.node, me, 5.0, 40.0, 7);
  older.stamp_s = 0.1;
  car.on_slots(older, 0.3);  // delivered late
  auto impossible = assignment(first.node, me, 6.0, 5.0, 9);
  impossible.stamp_s = 0.4;
  car.on_slots(impossible, 0.4);
  auto far = assignment(first.node, me, 1e7, 2e7, 9);
  far.stamp_s = 0.5;
  car.on_slots(far, 0.5);
  EXPECT_EQ(car.counters().slots, 1);
  EXPECT_EQ(car.counters().slot_tables_rejected, 3);
  std::optional<double> entered;
  for (int k = 0; k < static_cast<int>(45.0 / kDt) && !entered; ++k) {
    car.step(k * kDt, kDt);
    if (car.s_m() + 0.5 * params.length_m > first.entry_s_m) {
      entered = (k + 1) * kDt;
    }
  }
  ASSERT_TRUE(entered);
  EXPECT_GE(*entered, 25.0 - 0.1 - kDt);
}

// A car does not enter with a slot while its owner's lease has lapsed (crashed or cut-off
// owner: it cannot vouch for the slot); once the owner is heard again, its next slot is used.
TEST(Onboard, NoEntryWhileTheOwnersLeaseHasLapsed)
{
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  const auto & first = car.itinerary().crossroads().front();
  car.on_ownership(heartbeat(0, 1, 0.0, {first.node}, 5.0));
  car.on_slots(assignment(first.node, trip.vehicle_id, 8.0, 23.0), 0.0);
  ASSERT_EQ(car.counters().slots, 1);
  std::optional<double> entered;
  for (int k = 0; k < static_cast<int>(60.0 / kDt) && !entered; ++k) {
    const double now = k * kDt;
    if (k == static_cast<int>(20.0 / kDt)) {
      car.on_ownership(heartbeat(0, 2, now, {first.node}, 100.0));
      auto again = assignment(first.node, trip.vehicle_id, 25.0, 40.0, 2);
      again.stamp_s = now;
      car.on_slots(again, now);
    }
    car.step(now, kDt);
    if (car.s_m() + 0.5 * params.length_m > first.entry_s_m) {
      entered = now + kDt;
    }
  }
  ASSERT_TRUE(entered);
  EXPECT_GE(*entered, 25.0 - 0.1 - kDt) << "not in the first slot, whose owner had lapsed";
  EXPECT_EQ(car.counters().slots, 2);
}

// A car held at a stop line says why (the vehicle process logs it when it lasts): no slot, an
// owner whose lease lapsed, a slot that opens later than the car could be there.
TEST(Onboard, SaysWhyItWaitsAtTheStopLine)
{
  using Why = Onboard::EntryRefusal::Why;
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  const auto & first = car.itinerary().crossroads().front();
  car.on_ownership(heartbeat(0, 1, 0.0, {first.node}, 1e9));
  auto step_until = [&](double from_s, double to_s) {
    for (double now = from_s; now < to_s - 1e-9; now += kDt) {
      car.step(now, kDt);
    }
  };
  step_until(0.0, 20.0);
  ASSERT_NEAR(car.v_mps(), 0.0, 1e-9);
  ASSERT_TRUE(car.entry_refusal());
  EXPECT_EQ(car.entry_refusal()->why, Why::NoSlot);
  EXPECT_EQ(car.entry_refusal()->stop_line_of, first.node);
  EXPECT_EQ(car.entry_refusal()->crossroad_id, first.node);

  auto later = assignment(first.node, trip.vehicle_id, 40.0, 55.0);
  later.stamp_s = 20.0;
  car.on_slots(later, 20.0);
  step_until(20.0, 25.0);
  ASSERT_TRUE(car.entry_refusal());
  EXPECT_EQ(car.entry_refusal()->why, Why::TooEarly);
  EXPECT_DOUBLE_EQ(car.entry_refusal()->b_s, 40.0);
  EXPECT_LT(car.entry_refusal()->a_s, 30.0) << "the earliest the front could be in the region";

  car.on_ownership(heartbeat(0, 2, 25.0, {first.node}, 1.0));
  step_until(25.0, 30.0);
  ASSERT_TRUE(car.entry_refusal());
  EXPECT_EQ(car.entry_refusal()->why, Why::OwnerLapsed);

  car.on_ownership(heartbeat(0, 3, 30.0, {first.node}, 1e9));
  step_until(30.0, 50.0);
  EXPECT_GT(car.s_m() + 0.5 * params.length_m, first.entry_s_m) << "in its slot, the car went";
  if (car.entry_refusal()) {
    EXPECT_NE(car.entry_refusal()->stop_line_of, first.node) << "(it may wait at the next one)";
  }
}

// A car ahead that falls silent while driving (its process died) brakes to a stop within its
// braking distance: we treat it as standing somewhere up to there, so we never pass the
// point where it would have come to rest (before, its last pose was forgotten once passed).
TEST(Onboard, ASilentCarAheadStaysAnObstacleWhereItWouldHaveStopped)
{
  const OnboardParams params;
  int checked = 0;
  for (const auto & trip : trips(1, 0.0)) {
    Onboard car(grid3(), trip, params);
    own_all(car);
    const auto & it = car.itinerary();
    if (it.crossroads().front().entry_s_m < 90.0) {
      continue;  // room for both cars before the first stop line
    }
    SCOPED_TRACE("vehicle " + std::to_string(trip.vehicle_id));
    constexpr double kV = 8.0;
    constexpr double kSilentAtS = 2.0;
    const double s0 = car.s_m() + 25.0;
    const double last_s = s0 + kV * kSilentAtS;
    const double rest_s = last_s + kV * kV / (2.0 * params.a_max_mps2);
    ASSERT_LT(rest_s, it.crossroads().front().entry_s_m - 5.0);
    double closest = 1e9;
    for (int k = 0; k < static_cast<int>(25.0 / kDt); ++k) {
      const double now = k * kDt;
      if (now <= kSilentAtS && k % 2 == 0) {
        car.on_state(agent_99_at(it, s0 + kV * now, kV, now, static_cast<std::uint64_t>(k + 1)), now);
      }
      car.step(now, kDt);
      closest = std::min(closest, (rest_s - 0.5 * params.length_m) - (car.s_m() + 0.5 * params.length_m));
    }
    EXPECT_GT(car.s_m(), last_s - 0.5 * params.length_m) << "it drove up past the last pose";
    EXPECT_GT(closest, 0.0) << "front never beyond the resting car's rear";
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// A car standing ahead that we stop hearing while an owner still lists it as heard is alive
// (our reader or participant is the one that lost it): it stays where it stood past the 30 s
// after which a silent car is forgotten, until no owner hears it any longer. Without the
// owner's word it is forgotten at 30 s, as a wreck is, and the car drives on through.
TEST(Onboard, ACarStandingAheadThatAnOwnerStillHearsIsNotForgotten)
{
  const OnboardParams params;
  int checked = 0;
  for (const auto & trip : trips(1, 0.0)) {
    Onboard probe(grid3(), trip, params);
    if (probe.itinerary().crossroads().front().entry_s_m < 90.0) {
      continue;  // room for both cars before the first stop line
    }
    SCOPED_TRACE("vehicle " + std::to_string(trip.vehicle_id));
    const auto crossroads = crossroads_passed(probe);
    const double standing_s = probe.s_m() + 40.0;
    constexpr double kSilentAfterS = 2.0;
    // Runs the follower for until_s; the owner lists vehicle 99 as heard until vouched_until_s.
    const auto run = [&](double vouched_until_s, double until_s) {
      Onboard car(grid3(), trip, params);
      std::uint64_t seq = 0;
      double front_max = -1e9;
      for (int k = 0; k < static_cast<int>(until_s / kDt); ++k) {
        const double now = k * kDt;
        if (k % 10 == 0) {  // 2 Hz, lease 2 s
          auto h = testing::heartbeat(0, ++seq, now, crossroads, 2.0);
          if (now < vouched_until_s) {
            h.heard = {99};
          }
          car.on_ownership(h);
        }
        if (now <= kSilentAfterS && k % 2 == 0) {
          car.on_state(agent_99_at(car.itinerary(), standing_s, 0.0, now,
                                   static_cast<std::uint64_t>(k + 1)), now);
        }
        car.step(now, kDt);
        front_max = std::max(front_max, car.s_m() + 0.5 * params.length_m);
      }
      return std::pair{front_max, car.counters().silent_cars_kept};
    };
    const double rear_99 = standing_s - 0.5 * params.length_m;
    const auto [kept_front, kept] = run(1e9, 70.0);
    EXPECT_LT(kept_front, rear_99) << "it stayed behind the car an owner still heard";
    EXPECT_EQ(kept, 1);
    const auto [released_front, released] = run(50.0, 70.0);
    EXPECT_GT(released_front, standing_s) << "once no owner heard it, it was forgotten";
    EXPECT_EQ(released, 1);
    const auto [unvouched_front, unvouched] = run(0.0, 50.0);
    EXPECT_GT(unvouched_front, standing_s) << "unheard by every owner, it was forgotten at 30 s";
    EXPECT_EQ(unvouched, 0);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(Onboard, ACarAheadFirstHeardInsideTheStoppingDistanceIsCountedOnce)
{
  const OnboardParams params;
  int checked = 0;
  for (const auto & trip : trips(1, 0.0)) {
    const auto standing = [](const Onboard & car, double s, double now) {
      return agent_99_at(car.itinerary(), s, 0.0, now, static_cast<std::uint64_t>(now * 100.0) + 1);
    };
    // Heard from the start, 60 m ahead: followed, never found late.
    Onboard early(grid3(), trip, params);
    own_all(early);
    if (early.itinerary().crossroads().front().entry_s_m < 90.0) {
      continue;  // room to get up to speed before the first stop line
    }
    SCOPED_TRACE("vehicle " + std::to_string(trip.vehicle_id));
    const double far_s = early.s_m() + 60.0;
    // Heard only once the follower is going and close: found late, once.
    Onboard late(grid3(), trip, params);
    own_all(late);
    std::optional<double> late_s;  // where the late one stands, once the follower is going
    for (int k = 0; k < static_cast<int>(12.0 / kDt); ++k) {
      const double now = k * kDt;
      if (k % 2 == 0) {
        early.on_state(standing(early, far_s, now), now);
      }
      if (!late_s && late.v_mps() > 5.0) {
        late_s = late.s_m() + 10.0;
      }
      if (late_s && k % 2 == 0) {
        late.on_state(standing(late, *late_s, now), now);
      }
      early.step(now, kDt);
      late.step(now, kDt);
    }
    ASSERT_TRUE(late_s.has_value()) << "the car never got going";
    EXPECT_EQ(early.counters().leaders_found_late, 0);
    EXPECT_FALSE(early.late_leader().has_value());
    EXPECT_EQ(late.counters().leaders_found_late, 1);
    ASSERT_TRUE(late.late_leader().has_value());
    EXPECT_EQ(late.late_leader()->id, 99u);
    EXPECT_LT(late.late_leader()->gap_m, late.late_leader()->stop_m);
    EXPECT_LT(late.late_leader()->heard_for_s, 0.2);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(Onboard, AHeldCarDoesNotDepartUntilReleased)
{
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, OnboardParams{});
  own_all(car);
  car.hold_departure(true);  // its process still discovering the others
  const double t0 = trip.depart_s;
  const double s0 = car.s_m();
  for (int k = 0; k < 40; ++k) {
    car.step(t0 + k * kDt, kDt);
  }
  EXPECT_FALSE(car.departed());
  EXPECT_EQ(car.s_m(), s0);
  EXPECT_EQ(car.v_mps(), 0.0);
  car.hold_departure(false);
  car.step(t0 + 40 * kDt, kDt);
  EXPECT_TRUE(car.departed());
  EXPECT_NEAR(car.departure_s(), t0 + 40 * kDt, 1e-9);
}

TEST(Onboard, WaitsForSpawnPredecessorsAndAClearSpawnPoint)
{
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  own_all(car);
  car.set_spawn_predecessors({42});
  for (int k = 0; k < 20; ++k) {
    car.step(k * kDt, kDt);
  }
  EXPECT_FALSE(car.departed());
  const double s0 = car.s_m();
  // 42 is heard, but standing on our spawn point: still no departure.
  const auto spawn = car.itinerary().position(s0);
  wire::VehicleState st;
  st.vehicle_id = 42;
  st.seq = 1;
  st.stamp_s = 1.0;
  st.state = wire::LayerState::STATE_FREE;
  st.route_seq = 1;
  st.x_m = spawn.x() + 5.0;
  st.y_m = spawn.y();
  st.length_m = 4.0;
  st.width_m = 1.8;
  car.on_state(st, 1.0);
  car.step(1.0, kDt);
  EXPECT_FALSE(car.departed());
  EXPECT_DOUBLE_EQ(car.s_m(), s0);
  // Once it has moved away (30 m) we go.
  st.seq = 2;
  st.stamp_s = 2.0;
  st.x_m = spawn.x() + 30.0;
  st.y_m = spawn.y() + 30.0;
  car.on_state(st, 2.0);
  car.step(2.0, kDt);
  EXPECT_TRUE(car.departed());
  EXPECT_DOUBLE_EQ(car.departure_s(), 2.0);
}

TEST(Onboard, DoesNotSpawnInFrontOfACarThatCannotStop)
{
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
  own_all(car);
  const double s0 = car.s_m();
  const auto spawn = car.itinerary().position(s0);
  const auto ahead = car.itinerary().position(s0 + 1.0);
  const core::Vec2 dir = (ahead - spawn).normalized();
  // A car in our lane 25 m short of the spawn point at 10 m/s: it needs 25 m to stop at
  // 2 m/s^2, plus a gap and both bodies. Its states come every 0.1 s as it drives on.
  wire::VehicleState st;
  st.vehicle_id = 7;
  st.state = wire::LayerState::STATE_FREE;
  st.route_seq = 1;
  st.theta_rad = std::atan2(dir.y(), dir.x());
  st.v_mps = 10.0;
  st.length_m = 4.0;
  st.width_m = 1.8;
  double departed_at = -1.0;
  double its_distance = 0.0;
  for (int k = 0; k < 100 && departed_at < 0.0; ++k) {
    const double t = k * kDt;
    its_distance = 25.0 - st.v_mps * t;  // along our lane, to the spawn point
    st.seq = static_cast<std::uint64_t>(k + 1);
    st.stamp_s = t;
    st.x_m = spawn.x() - its_distance * dir.x();
    st.y_m = spawn.y() - its_distance * dir.y();
    car.on_state(st, t);
    car.step(t, kDt);
    if (car.departed()) {
      departed_at = t;
    }
  }
  ASSERT_GE(departed_at, 0.0) << "never departed";
  EXPECT_LT(its_distance, 0.0) << "departed at t=" << departed_at << " s with the car "
                               << its_distance << " m short of the spawn point";
}

struct TripRun
{
  bool arrived{false};
  int bound_violations{0};    ///< steps where a state or control bound did not hold
  double max_abs_phi{0.0};
  std::vector<double> lateral_m;  ///< |rear axle - corridor centreline| after every step
  /// |rear axle - itinerary (lane centre)| after every step on a street: farther than 20 m
  /// from every crossroad pass and from both ends, and not in a U-turn
  std::vector<double> street_offset_m;
  /// |rear axle - corridor centreline| after every step in a crossroad (from its in-lane's end
  /// to its out-lane's start, by the itinerary) that the trip does not turn round in
  std::vector<double> crossroad_lateral_m;
  double trip_s{0.0};
  double free_flow_s{0.0};
  OnboardCounters counters;
};

// Drives one trip alone (agents get their slots from a SlotGranter) until it ends, checking
// every bound of the car model after every step.
TripRun drive_alone(const map::CityMap & city, scenario::Trip trip, double max_s)
{
  trip.depart_s = 0.0;
  Onboard car(city, trip, OnboardParams{});
  own_all(car);
  SlotGranter owner;
  TripRun run;
  const kinematics::CarParams & bounds = car.car_params();
  double last_v = 0.0;
  double last_s = car.s_m();
  // Where the corridor itself leaves the lane (bends sharper than the car turns inside it,
  // loops), guarded by rule 8: not counted as the car straying from its lane.
  const auto exits = tiji::lane_exits(car.corridor(), car.itinerary(),
                                      tiji::itinerary_s_along(car.corridor(), car.itinerary(), 0.5),
                                      0.5, kinematics::Footprint::from(car.car_params()), 0.2);
  for (int k = 0; k < static_cast<int>(max_s / kDt) && !car.ended(); ++k) {
    const double now = k * kDt;
    owner.before_step(car, now);
    car.step(now, kDt);
    const bool ok = kinematics::within_bounds(car.car_state(), car.last_control(), bounds, 1e-9) &&
                    std::abs(car.v_mps() - last_v) <= bounds.a_max_mps2 * kDt + 1e-9 &&
                    car.s_m() >= last_s - 1e-9;
    run.bound_violations += ok ? 0 : 1;
    last_v = car.v_mps();
    last_s = car.s_m();
    run.max_abs_phi = std::max(run.max_abs_phi, std::abs(car.car_state().phi_rad));
    const double cs = car.corridor_s_m();
    const double lateral = std::abs(car.corridor().project(car.car_state().position(), cs - 2.0, cs + 2.0).lateral_m);
    run.lateral_m.push_back(lateral);
    const map::Itinerary & it = car.itinerary();
    const core::Vec2 axle = car.car_state().position();
    const double s_axle = it.project(axle, car.s_m() - 15.0, car.s_m() + 5.0);
    const bool near_crossroad = std::any_of(it.crossroads().begin(), it.crossroads().end(), [&](const auto & c) {
      return s_axle > c.entry_s_m - 20.0 && s_axle < c.exit_s_m + 20.0;
    });
    const bool u_turn =
      std::abs(core::wrap_angle(it.heading_rad(s_axle + 20.0) - it.heading_rad(s_axle - 20.0))) > 2.0;
    const bool lane_exit = std::any_of(exits.begin(), exits.end(), [&](const auto & x) {
      return cs > x.cs_begin_m - 5.0 && cs < x.cs_end_m + 5.0;
    });
    const bool in_crossroad = std::any_of(it.crossroads().begin(), it.crossroads().end(), [&](const auto & c) {
      return s_axle > c.entry_s_m && s_axle < c.exit_s_m;
    });
    if (in_crossroad && !u_turn) {
      run.crossroad_lateral_m.push_back(lateral);
    }
    if (!near_crossroad && !u_turn && !lane_exit && s_axle > 20.0 && s_axle < it.length_m() - 20.0) {
      run.street_offset_m.push_back((it.position(s_axle) - axle).norm());
    }
  }
  run.arrived = car.ended();
  run.trip_s = car.arrival_s() - car.departure_s();
  run.free_flow_s = car.free_flow_s();
  run.counters = car.counters();
  return run;
}

double quantile(std::vector<double> v, double q)
{
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

bool turns(const Onboard & car)
{
  return std::any_of(car.itinerary().crossroads().begin(), car.itinerary().crossroads().end(),
                     [&](const auto & pass) {
                       const double a = car.itinerary().heading_rad(pass.entry_s_m - 1.0);
                       const double b = car.itinerary().heading_rad(pass.exit_s_m + 1.0);
                       return std::abs(core::wrap_angle(b - a)) > 0.5;
                     });
}

// The default fleet's trips on the built-in city (grid:4x4, 15 vehicles, a quarter dynamic
// obstacles): every car arrives, every bound of the model holds at every step, the rear
// axle stays within 0.3 m of the corridor centreline (measured: 0.21 m at most, in the
// 6 m-radius crossroad turns), the car steers in turns (|phi| up to 0.45-0.49 rad measured),
// and no plan fails.
TEST(OnboardCar, DrivesWholeTripsOnTheBuiltInCity)
{
  const map::CityMap city = map::load_city("grid:4x4");
  scenario::ScenarioParams p;
  p.vehicles = 15;
  const auto fleet = scenario::make_trips(city, p);
  int turning = 0;
  for (const auto & trip : fleet) {
    SCOPED_TRACE("vehicle " + std::to_string(trip.vehicle_id));
    const TripRun run = drive_alone(city, trip, 400.0);
    ASSERT_TRUE(run.arrived);
    EXPECT_GE(run.trip_s, run.free_flow_s - kDt) << "never faster than alone at top speed";
    EXPECT_EQ(run.bound_violations, 0);
    EXPECT_EQ(run.counters.stop_lines_run, 0) << "entered a crossroad region it had not decided to";
    EXPECT_LT(run.counters.lateral_max_m, 0.3);
    EXPECT_LT(*std::max_element(run.lateral_m.begin(), run.lateral_m.end()), 0.3);
    EXPECT_GT(run.counters.plans, 0);
    EXPECT_EQ(run.counters.plan_failures, 0);
    if (turns(Onboard(city, trip, OnboardParams{}))) {
      ++turning;
      EXPECT_GT(run.max_abs_phi, 0.3) << "steers in its turns";
    } else {
      EXPECT_LT(run.max_abs_phi, 0.05) << "straight on";
    }
  }
  EXPECT_GE(turning, 10);
}

// 40 trips on the real Krems map (routes up to 800 m, as the Krems fleet test): every car
// arrives, every bound holds at every step, and on streets the car stays near its lane
// centre. Measured lateral deviation of the rear axle from the corridor centreline over all
// steps: median 0.012 m, p95 0.12 m, p99 0.19 m, max 1.19 m (inside crossroads: p99 0.12 m,
// max 0.19 m); the tail is at bends the corridor rounds tighter than the car can turn (short
// pieces between corners), where the car swings wide and rejoins. Before crossroad turns got
// at least the car's turning radius (session 31): p99 0.24 m, max 2.15 m, in crossroads 0.28 m.
TEST(OnboardCar, DrivesWholeTripsOnKrems)
{
  const std::string path = coopnav::testing::shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  scenario::ScenarioParams p;
  p.vehicles = 40;
  p.max_route_m = 800.0;
  const auto fleet = scenario::make_trips(city, p);
  std::vector<double> lateral;
  std::vector<double> street_offset;
  std::vector<double> in_crossroads;
  int steering = 0;
  for (const auto & trip : fleet) {
    SCOPED_TRACE("vehicle " + std::to_string(trip.vehicle_id));
    const TripRun run = drive_alone(city, trip, 600.0);
    ASSERT_TRUE(run.arrived);
    EXPECT_GE(run.trip_s, run.free_flow_s - kDt) << "never faster than alone at top speed";
    EXPECT_EQ(run.bound_violations, 0);
    EXPECT_EQ(run.counters.stop_lines_run, 0) << "entered a crossroad region it had not decided to";
    lateral.insert(lateral.end(), run.lateral_m.begin(), run.lateral_m.end());
    street_offset.insert(street_offset.end(), run.street_offset_m.begin(), run.street_offset_m.end());
    in_crossroads.insert(in_crossroads.end(), run.crossroad_lateral_m.begin(), run.crossroad_lateral_m.end());
    steering += run.max_abs_phi > 0.3 ? 1 : 0;
  }
  // Two trips of the 30-vehicle Krems fleet that start through a cluster of three crossroads
  // with a U-turn loop (where a corridor-to-itinerary table once lost track and ended the
  // trips after a few metres): they drive to their goal.
  scenario::ScenarioParams full;
  full.vehicles = 30;
  const auto fleet30 = scenario::make_trips(city, full);
  for (const std::size_t i : {std::size_t{3}, std::size_t{10}}) {
    SCOPED_TRACE("30-vehicle fleet, vehicle " + std::to_string(i));
    const TripRun run = drive_alone(city, fleet30[i], 600.0);
    ASSERT_TRUE(run.arrived);
    EXPECT_GE(run.trip_s, run.free_flow_s - kDt);
    EXPECT_EQ(run.bound_violations, 0);
    EXPECT_EQ(run.counters.stop_lines_run, 0) << "entered a crossroad region it had not decided to";
  }
  std::printf("rear axle from the corridor: median %.3f p95 %.3f p99 %.3f max %.3f m over %zu steps\n",
              quantile(lateral, 0.5), quantile(lateral, 0.95), quantile(lateral, 0.99),
              quantile(lateral, 1.0), lateral.size());
  std::printf("in crossroads: median %.3f p99 %.3f max %.3f m over %zu steps\n", quantile(in_crossroads, 0.5),
              quantile(in_crossroads, 0.99), quantile(in_crossroads, 1.0), in_crossroads.size());
  EXPECT_LT(quantile(lateral, 0.5), 0.05);
  EXPECT_LT(quantile(lateral, 0.95), 0.2);
  EXPECT_LT(quantile(lateral, 0.99), 0.3);
  EXPECT_LT(quantile(lateral, 1.0), 1.6);
  EXPECT_GT(in_crossroads.size(), 1000u);
  EXPECT_LT(quantile(in_crossroads, 1.0), map::StopLineParams{}.clearance_m);
  // On streets the car keeps to its lane (3-3.5 m wide, the car 1.8 m) outside the lane exits
  // of rule 8 (bends sharper than the car turns inside its lane). Measured: median 0.012 m,
  // p99 0.50 m, max 1.20 m (with those bends: p99 0.98 m, max 2.6 m); before
  // the street corner offset (StopLineParams::street_corner_offset_m) and the street anchors,
  // p99 1.27 m and max 6.2 m.
  std::printf("street offset from the lane centre: median %.3f p99 %.3f p99.9 %.3f max %.3f m over %zu steps\n",
              quantile(street_offset, 0.5), quantile(street_offset, 0.99),
              quantile(street_offset, 0.999), quantile(street_offset, 1.0), street_offset.size());
  EXPECT_GT(street_offset.size(), 10000u);
  EXPECT_LT(quantile(street_offset, 0.99), 0.8);
  EXPECT_LT(quantile(street_offset, 1.0), 1.6);
  EXPECT_GE(steering, 30);
}

// Krems crossroad 301 (N = 100, seed 2, vehicle 59 from lane 650 onto 788): a 116-degree turn,
// whose arc within the 2.5 m corner offset had a 2.8 m radius, tighter than the 4.1 m the car
// can turn. The car swung wide of it by 1.5-1.7 m as it came out of the crossroad, where the
// stop lines and clearing points keep clear of the corridor by 0.5 m only. A crossroad turn's arc now gets at
// least the car's turning radius (map::driven_rounding, min_corner_radius_m): the car stays
// within the stop lines' clearance of its corridor.
TEST(OnboardCar, KremsSharpCrossroadTurnIsDrivenOnItsCorridor)
{
  const std::string path = coopnav::testing::shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  const TripRun run = drive_alone(city, trip_along(city, 59, {649, 650, 788}, 0.0, false), 120.0);
  ASSERT_TRUE(run.arrived);
  EXPECT_EQ(run.bound_violations, 0);
  ASSERT_FALSE(run.crossroad_lateral_m.empty());
  const double worst = *std::max_element(run.lateral_m.begin(), run.lateral_m.end());
  std::printf("crossroad 301: rear axle at most %.2f m from the corridor (%.2f m inside crossroads)\n", worst,
              quantile(run.crossroad_lateral_m, 1.0));
  EXPECT_LT(worst, map::StopLineParams{}.clearance_m);
}

// Krems crossroads 149 and 139 lie 1 m apart on a dogleg that the corridor cuts: the
// itinerary arc length of the body jumps 4.2 m there while the car moves 1 m, from before
// 149's region onto 139's entry. A car that has 149's slot but must wait for 139's (another
// car crosses there first) cannot wait between the two: it would stand in 149's region, with
// its front bumper nearest the polygon past 139's entry (measured: 1.25 m past, stopped at
// 139's stop line). So it decides both together and waits before 149. Before, its stop law
// for 139, measured along the itinerary alone, could come too late once in 149 (the CI
// collision of 2026-12-17: the front counted as past 139's entry undecided).
TEST(OnboardCar, DecidesTwoCrossroadsACarLengthApartTogether)
{
  const std::string path = coopnav::testing::shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  scenario::ScenarioParams p;
  p.vehicles = 50;
  p.max_route_m = 800.0;
  scenario::Trip trip = scenario::make_trips(city, p)[2];
  trip.depart_s = 0.0;
  const OnboardParams params;
  Onboard car(city, trip, params);
  own_all(car);
  const auto & passes = car.itinerary().crossroads();
  const auto at = [&](std::uint32_t node) {
    return std::find_if(passes.begin(), passes.end(), [&](const auto & c) { return c.node == node; });
  };
  ASSERT_NE(at(149), passes.end()) << "the scenario changed: pick the trip through the dogleg";
  ASSERT_EQ(std::next(at(149)), at(139));
  const double entry_149 = at(149)->entry_s_m;
  const double entry_139 = at(139)->entry_s_m;
  ASSERT_LT(entry_139 - at(149)->exit_s_m, 2.0);
  constexpr double kOpens = 90.0;  // alone, the car is at 149 after about 62 s
  SlotGranter owner;
  owner.hold_back(139, kOpens);
  double front_before_slot = 0.0;
  double bumper_waiting = 0.0;
  double waited_s = 0.0;
  for (int k = 0; k < static_cast<int>(400.0 / kDt) && !car.ended(); ++k) {
    const double now = k * kDt;
    owner.before_step(car, now);
    car.step(now, kDt);
    if (now + kDt >= kOpens || car.s_m() < entry_149 - 40.0) {
      continue;
    }
    front_before_slot = std::max(front_before_slot, car.s_m() + 0.5 * params.length_m);
    if (car.v_mps() < 0.05) {
      const auto & st = car.car_state();
      const double ahead = params.length_m - params.rear_axle_offset_m;
      const core::Vec2 bumper{st.x_m + ahead * std::cos(st.theta_rad),
                              st.y_m + ahead * std::sin(st.theta_rad)};
      bumper_waiting = std::max(
        bumper_waiting, car.itinerary().project(bumper, entry_149 - 40.0, entry_139 + 10.0));
      waited_s += kDt;
    }
  }
  EXPECT_TRUE(car.ended());
  EXPECT_GT(waited_s, 10.0) << "it waits for 139's slot";
  EXPECT_LT(bumper_waiting, entry_149) << "waiting, its bumper is out of both regions";
  EXPECT_LT(front_before_slot, entry_139);
  EXPECT_EQ(car.counters().stop_lines_run, 0);
  EXPECT_GE(car.counters().crossings_decided_together, 1);
}

// A slot that opens later than the car could arrive: fixed-t_g Tiji (CDL) brings it at its
// turn speed to the point where the laws decide, at the time from which their fastest
// approach enters when the slot opens. The front enters the region never before the slot
// opens, and measured 0.05-0.2 s after (one control step of detection included), at the
// turn speed (straight on: at full speed, after waiting far enough back).
TEST(OnboardCar, MeetsAFutureSlotWithFixedTimeTiji)
{
  const OnboardParams params;
  for (const double slot_entry : {20.0, 30.0}) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      for (const auto & trip : trips(seed, 0.0)) {
        SCOPED_TRACE("slot " + std::to_string(slot_entry) + " seed " + std::to_string(seed) +
                     " vehicle " + std::to_string(trip.vehicle_id));
        Onboard car(grid3(), trip, params);
        own_all(car);
        const auto & first = car.itinerary().crossroads().front();
        car.on_slots(assignment(first.node, trip.vehicle_id, slot_entry, slot_entry + 15.0), 0.0);
        std::optional<double> entered;
        for (int k = 0; k < static_cast<int>((slot_entry + 10.0) / kDt) && !entered; ++k) {
          car.step(k * kDt, kDt);
          if (car.s_m() + 0.5 * params.length_m > first.entry_s_m) {
            entered = (k + 1) * kDt;
          }
        }
        ASSERT_TRUE(entered);
        EXPECT_GE(*entered, slot_entry);
        EXPECT_LE(*entered, slot_entry + 0.3);
        const auto c = car.counters();
        EXPECT_GT(c.plans_fixed, 20) << "fixed-t_g plans while early";
        EXPECT_EQ(c.plan_failures, 0);
        EXPECT_EQ(c.slots_given_up, 0);
      }
    }
  }
}

// The published state is the simulated car: body centre, heading, steering, speed and the
// applied acceleration, with s the body centre's arc length.
TEST(OnboardCar, PublishesTheRealPose)
{
  const OnboardParams params;
  const auto trip = trips(1, 1.0).front();  // a dynamic obstacle: crosses without slots
  Onboard car(grid3(), trip, params);
  own_all(car);
  double max_phi = 0.0;
  for (int k = 0; k < static_cast<int>(60.0 / kDt) && !car.ended(); ++k) {
    car.step(k * kDt, kDt);
    const auto st = car.state_message(k * kDt);
    const auto & x = car.car_state();
    const double ahead = 0.5 * params.length_m - params.rear_axle_offset_m;
    ASSERT_NEAR(st.x_m, x.x_m + ahead * std::cos(x.theta_rad), 1e-9);
    ASSERT_NEAR(st.y_m, x.y_m + ahead * std::sin(x.theta_rad), 1e-9);
    ASSERT_NEAR(core::wrap_angle(st.theta_rad - x.theta_rad), 0.0, 1e-9);
    ASSERT_LE(std::abs(st.theta_rad), core::kPi + 1e-12);
    ASSERT_DOUBLE_EQ(st.phi_rad, x.phi_rad);
    ASSERT_DOUBLE_EQ(st.v_mps, x.v_mps);
    ASSERT_DOUBLE_EQ(st.a_mps2, car.last_control().a_mps2);
    ASSERT_DOUBLE_EQ(st.s_m, car.s_m());
    // The reported centre is where the itinerary is at s, within the corridor's rounding.
    ASSERT_LT((car.itinerary().position(st.s_m) - core::Vec2(st.x_m, st.y_m)).norm(), 2.6);
    max_phi = std::max(max_phi, std::abs(st.phi_rad));
  }
  EXPECT_TRUE(car.ended());
  EXPECT_GT(max_phi, 0.3);
}

TEST(OnboardCar, CarGeometryMustMatchTheLaws)
{
  OnboardParams params;
  kinematics::CarParams car;
  car.length_m = 4.5;
  const auto trip = trips(1, 0.0).front();
  EXPECT_THROW(Onboard(grid3(), trip, params, car), std::invalid_argument);
  params.length_m = 4.5;
  EXPECT_NO_THROW(Onboard(grid3(), trip, params, car));
}

}  // namespace
}  // namespace coopnav::vehicle::test
