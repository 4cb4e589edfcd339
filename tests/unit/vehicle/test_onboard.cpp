// Onboard stack without middleware on grid:3x3: an agent never enters a crossroad without a
// slot, uses a slot it is given, obeys its speed and acceleration bounds; a dynamic obstacle
// alone drives to its goal; orders are acknowledged once.
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/vehicle/onboard.hpp"

namespace coopnav::vehicle::test
{
namespace
{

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

TEST(Onboard, SlotForSomebodyElseOrAnotherCrossroadIsNoSlot)
{
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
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
      EXPECT_TRUE(car.dynamic_obstacle());
      BoundsChecker bounds(trip.v_max_mps, params.a_max_mps2);
      int k = 0;
      for (; k < static_cast<int>(200.0 / kDt) && !car.ended(); ++k) {
        car.step(k * kDt, kDt);
        bounds.after_step(car);
      }
      ASSERT_TRUE(car.ended());
      EXPECT_GT(car.s_m(), car.itinerary().crossroads().back().exit_s_m);
      // Never faster than the free-flow profile from its departure.
      EXPECT_GE(car.arrival_s() - car.departure_s(), car.free_flow_s() - kDt);
      EXPECT_EQ(car.state_message(k * kDt).state, wire::LayerState::STATE_END);
      // Dynamic obstacles do not coordinate: no ACK, no slot taken.
      Onboard other(grid3(), trip, params);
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

TEST(Onboard, WaitsForSpawnPredecessorsAndAClearSpawnPoint)
{
  const OnboardParams params;
  const auto trip = trips(1, 0.0).front();
  Onboard car(grid3(), trip, params);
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

}  // namespace
}  // namespace coopnav::vehicle::test
