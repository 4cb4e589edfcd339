// Rule 8 (docs/ARCHITECTURE.md): a car whose corridor takes its body out of its lane on a
// street goes into that stretch only when nobody is, or will be, in its sweep while it is
// there. Two cars meet at the 90-degree bend of a narrow two-way street (tests/resources/maps/
// sharp_bend.osm), where the corridors take both out of their lanes: without the rule they
// touch at most of these departures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/vehicle/onboard.hpp"

namespace coopnav::vehicle::test
{
namespace
{

constexpr double kDt = 0.05;

const map::CityMap & bend_city()
{
  static const map::CityMap city =
    map::load_city(std::string(TEST_RESOURCES_DIR) + "/maps/sharp_bend.osm");
  return city;
}

scenario::Trip trip_on(std::uint32_t id, std::uint32_t edge, double depart_s, bool dynamic)
{
  const auto & e = bend_city().tg().edge(edge);
  scenario::Trip t;
  t.vehicle_id = id;
  t.dynamic_obstacle = dynamic;
  t.start_edge = edge;
  t.goal_edge = edge;
  t.route.nodes = {e.from, e.to};
  t.route.edges = {edge};
  t.route.cost_m = e.length_m;
  t.depart_s = depart_s;
  t.v_max_mps = 8.0;
  return t;
}

struct BendRun
{
  int overlaps{0};  ///< steps at which the two bodies touched
  bool both_arrived{false};
  int waits{0};     ///< lane-exit holds, both cars
  int exits{0};     ///< lane exits guarded, both cars
};

// Both cars drive their lane of the street; each hears the other's state and route every step.
BendRun meet_at_the_bend(std::uint32_t id_a, std::uint32_t id_b, double b_later_s, bool dynamic_a,
                         bool dynamic_b)
{
  const map::CityMap & city = bend_city();
  const OnboardParams params;
  Onboard a(city, trip_on(id_a, 0, std::max(0.0, -b_later_s), dynamic_a), params);
  Onboard b(city, trip_on(id_b, 1, std::max(0.0, b_later_s), dynamic_b), params);
  a.on_route(b.route_message(0.0));
  b.on_route(a.route_message(0.0));
  BendRun run;
  for (int k = 0; k < static_cast<int>(120.0 / kDt) && !(a.ended() && b.ended()); ++k) {
    const double now = k * kDt;
    a.on_state(b.state_message(now), now);
    b.on_state(a.state_message(now), now);
    a.step(now, kDt);
    b.step(now, kDt);
    const auto & x = a.car_state();
    const auto & y = b.car_state();
    if (a.departed() && b.departed() && !a.ended() && !b.ended() &&
        kinematics::footprints_overlap({kinematics::Footprint::from(a.car_params()), x.x_m, x.y_m, x.theta_rad},
                                       {kinematics::Footprint::from(b.car_params()), y.x_m, y.y_m, y.theta_rad})) {
      ++run.overlaps;
    }
  }
  run.both_arrived = a.ended() && b.ended();
  run.waits = a.counters().lane_exit_waits + b.counters().lane_exit_waits;
  run.exits = a.counters().lane_exits + b.counters().lane_exits;
  return run;
}

// Agents and uncontrolled vehicles alike (and one of each, where the uncontrolled one goes
// first), whichever id is lower, over departures that bring them to the bend together or a
// little apart: never a contact, both arrive, and somebody held.
TEST(LaneExitRule, TwoCarsMeetingAtASharpBendNeverTouch)
{
  int holds = 0;
  const std::vector<std::pair<bool, bool>> kinds{{false, false}, {true, true}, {false, true}, {true, false}};
  for (const auto & [dynamic_a, dynamic_b] : kinds) {
    for (const auto & [id_a, id_b] : std::vector<std::pair<std::uint32_t, std::uint32_t>>{{1, 2}, {2, 1}}) {
      for (const double b_later : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
        SCOPED_TRACE(std::string(dynamic_a ? "dynamic" : "agent") + " " + std::to_string(id_a) + " turns left, " +
                     (dynamic_b ? "dynamic " : "agent ") + std::to_string(id_b) + " right, " +
                     std::to_string(b_later) + " s later");
        const BendRun run = meet_at_the_bend(id_a, id_b, b_later, dynamic_a, dynamic_b);
        EXPECT_EQ(run.overlaps, 0);
        EXPECT_TRUE(run.both_arrived);
        EXPECT_GE(run.exits, 2) << "both directions leave their lanes at this bend";
        holds += run.waits;
      }
    }
  }
  EXPECT_GT(holds, 0);
}

// Alone on the street, a car drives through its lane exit without holding.
TEST(LaneExitRule, ACarAloneDoesNotHold)
{
  const map::CityMap & city = bend_city();
  for (std::uint32_t edge = 0; edge < 2; ++edge) {
    Onboard car(city, trip_on(1, edge, 0.0, false), OnboardParams{});
    for (int k = 0; k < static_cast<int>(60.0 / kDt) && !car.ended(); ++k) {
      car.step(k * kDt, kDt);
    }
    EXPECT_TRUE(car.ended());
    EXPECT_GE(car.counters().lane_exits, 1);
    EXPECT_EQ(car.counters().lane_exit_waits, 0);
  }
}

}  // namespace
}  // namespace coopnav::vehicle::test
