// The sensor-driven layer inside the onboard stack (no middleware): a car whose lane is
// blocked by a parked car sees it with its range sensor, stops before it, dodges around it
// through the opposite lane on an OMPL escape checked against its occupancy grid, hands
// control back and arrives; its footprint never touches the obstacle and every bound of the
// car model holds at every step. It waits while somebody comes the other way. A lane closed at
// its mouth is no dodge: the car sees it before its crossroad and takes another way (D* Lite).
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "coopnav/core/angles.hpp"
#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/scenario/obstacles.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/vehicle/onboard.hpp"
#include "onboard_harness.hpp"

namespace coopnav::vehicle::test
{
namespace
{

constexpr double kDt = 0.05;

const map::CityMap & grid4()
{
  static const map::CityMap city = map::load_city("grid:4x4");
  return city;
}

// Every obstacle the placement rules allow (one per street), so that most trips meet some.
std::vector<scenario::StaticObstacle> all_obstacles(const map::CityMap & city)
{
  scenario::ObstacleParams p;
  for (p.count = 200; p.count > 0; --p.count) {
    try {
      return scenario::place_obstacles(city, p);
    } catch (const scenario::ScenarioError &) {
    }
  }
  return {};
}

std::vector<sensing::Shape> shapes(const std::vector<scenario::StaticObstacle> & obstacles)
{
  std::vector<sensing::Shape> out;
  for (const auto & o : obstacles) {
    out.push_back(sensing::box(o.centre, o.heading_rad, o.length_m, o.width_m));
  }
  return out;
}

bool on_route(const scenario::Trip & trip, const scenario::StaticObstacle & o)
{
  return std::find(trip.route.edges.begin(), trip.route.edges.end(), o.tg_edge) !=
         trip.route.edges.end();
}

int obstacles_on_route(const scenario::Trip & trip,
                       const std::vector<scenario::StaticObstacle> & obstacles)
{
  return static_cast<int>(std::count_if(obstacles.begin(), obstacles.end(),
                                        [&](const auto & o) { return on_route(trip, o); }));
}

// The first agent of the default fleet (15 vehicles) whose route meets exactly one obstacle,
// and that obstacle.
struct OneObstacleTrip
{
  scenario::Trip trip;
  scenario::StaticObstacle obstacle;
};

std::optional<OneObstacleTrip> one_obstacle_trip(
  const map::CityMap & city, const std::vector<scenario::StaticObstacle> & obstacles)
{
  scenario::ScenarioParams p;
  p.vehicles = 15;
  for (const auto & t : scenario::make_trips(city, p)) {
    if (t.dynamic_obstacle || obstacles_on_route(t, obstacles) != 1) {
      continue;
    }
    for (const auto & o : obstacles) {
      if (on_route(t, o)) {
        return OneObstacleTrip{t, o};
      }
    }
  }
  return std::nullopt;
}

struct DodgeRun
{
  bool arrived{false};
  int bound_violations{0};
  int obstacle_contacts{0};  ///< steps where the footprint touched an obstacle
  int dodge_steps{0};
  OnboardCounters counters;
  double trip_s{0.0};
  double free_flow_s{0.0};
};

// States of other vehicles heard at a given time.
using Others = std::function<std::vector<wire::VehicleState>(double now_s)>;

// Called after every step.
using Watch = std::function<void(const Onboard & car, double now_s)>;

DodgeRun drive(const map::CityMap & city, scenario::Trip trip,
               const std::vector<sensing::Shape> & world, double max_s, const Others & others = {},
               const Watch & watch = {}, double sensor_range_m = 30.0)
{
  trip.depart_s = 0.0;
  Onboard car(city, trip, OnboardParams{});
  SensorLayerParams sdl;
  sdl.sensor.range_m = sensor_range_m;
  sdl.escape.goal_heading_tolerance_rad = 0.2;
  sdl.escape.goal_speed_tolerance_mps = 6.0;
  sdl.escape.solve_time_s = 0.2;
  escape::KinodynamicPlanner::set_seed(1);
  car.enable_sensor_layer(world, sdl, trip.vehicle_id);
  own_city(car, city);  // a car that replans needs the owners of its new crossroads
  SlotGranter owner;
  DodgeRun run;
  const kinematics::CarParams & bounds = car.car_params();
  const kinematics::Footprint body = kinematics::Footprint::from(bounds);
  double last_v = 0.0;
  for (int k = 0; k < static_cast<int>(max_s / kDt) && !car.ended(); ++k) {
    const double now = k * kDt;
    if (others) {
      for (auto st : others(now)) {
        st.stamp_s = now;
        st.seq = static_cast<std::uint64_t>(k + 1);
        car.on_state(st, now);
      }
    }
    owner.before_step(car, now);
    car.step(now, kDt);
    const bool ok = kinematics::within_bounds(car.car_state(), car.last_control(), bounds, 1e-9) &&
                    std::abs(car.v_mps() - last_v) <= bounds.a_max_mps2 * kDt + 1e-9;
    run.bound_violations += ok ? 0 : 1;
    last_v = car.v_mps();
    const auto & x = car.car_state();
    for (const auto & o : world) {
      run.obstacle_contacts += kinematics::footprints_overlap({body, x.x_m, x.y_m, x.theta_rad}, o) ? 1 : 0;
    }
    run.dodge_steps += car.dodging() ? 1 : 0;
    if (watch) {
      watch(car, now + kDt);
    }
  }
  run.arrived = car.ended();
  run.counters = car.counters();
  run.trip_s = car.arrival_s() - car.departure_s();
  run.free_flow_s = car.free_flow_s();
  return run;
}

// The default fleet's trips on the built-in city with a parked car on every street that can
// hold one: each car that meets some dodges each (at least once per obstacle on its route),
// never touches one, keeps every bound, and arrives; the cars that meet none never dodge.
TEST(Dodge, AroundParkedCarsOnTheBuiltInCity)
{
  const map::CityMap & city = grid4();
  const auto obstacles = all_obstacles(city);
  ASSERT_GE(obstacles.size(), 10U);
  const auto world = shapes(obstacles);
  scenario::ScenarioParams p;
  p.vehicles = 15;
  int met = 0;
  for (const auto & trip : scenario::make_trips(city, p)) {
    SCOPED_TRACE("vehicle " + std::to_string(trip.vehicle_id));
    const int on_route = obstacles_on_route(trip, obstacles);
    const DodgeRun run = drive(city, trip, world, 600.0);
    EXPECT_TRUE(run.arrived);
    EXPECT_EQ(run.bound_violations, 0);
    EXPECT_EQ(run.obstacle_contacts, 0);
    EXPECT_GE(run.counters.dodges_completed, on_route);
    if (on_route == 0) {
      EXPECT_EQ(run.counters.dodges, 0);
    }
    EXPECT_GT(run.counters.scans, 0);
    met += on_route > 0 ? 1 : 0;
    std::printf("vehicle %u: %d obstacles on route, %d dodges (%d aborted, %d deferred, %d "
                "escape failures), escape median %.1f ms, trip %.1f s (free flow %.1f s)\n",
                trip.vehicle_id, on_route, run.counters.dodges, run.counters.dodges_aborted,
                run.counters.dodges_deferred, run.counters.escape_failures,
                run.counters.escape_plan_median_ms, run.trip_s, run.free_flow_s);
  }
  EXPECT_GE(met, 5);
}

// A car standing in the opposite lane beside the parked car (heard, heading the other way)
// until 10 s after ours came near: ours waits at its standoff, dodges once the other has
// gone, and never touches either.
TEST(Dodge, WaitsWhileSomebodyComesTheOtherWay)
{
  const map::CityMap & city = grid4();
  const auto obstacles = all_obstacles(city);
  const auto world = shapes(obstacles);
  const auto scene = one_obstacle_trip(city, obstacles);
  ASSERT_TRUE(scene);
  const scenario::Trip * trip = &scene->trip;
  const scenario::StaticObstacle * obstacle = &scene->obstacle;
  wire::VehicleState other;
  other.vehicle_id = 999;
  other.kind = wire::VehicleKind::KIND_AGENT;
  other.state = wire::LayerState::STATE_FREE;
  const core::Vec2 left{-std::sin(obstacle->heading_rad), std::cos(obstacle->heading_rad)};
  const core::Vec2 at = obstacle->centre + 4.0 * left;  // centre of the opposite lane
  other.x_m = at.x();
  other.y_m = at.y();
  other.theta_rad = core::wrap_angle(obstacle->heading_rad + core::kPi);
  other.length_m = 4.0;
  other.width_m = 1.8;
  const sensing::Shape other_box = sensing::box(at, other.theta_rad, 4.0, 1.8);
  // The other car leaves 10 s after ours came within 30 m of the parked car.
  double near_s = -1.0;
  const auto there = [&](double now) { return near_s < 0.0 || now < near_s + 10.0; };
  const auto others = [&](double now) {
    return there(now) ? std::vector<wire::VehicleState>{other} : std::vector<wire::VehicleState>{};
  };
  int touches_other = 0;
  double dodge_start_s = -1.0;
  double gone_s = 0.0;
  const auto watch = [&](const Onboard & car, double now) {
    const auto & x = car.car_state();
    if (near_s < 0.0 && (x.position() - obstacle->centre).norm() < 30.0) {
      near_s = now;
    }
    gone_s = near_s + 10.0;
    const kinematics::PlacedFootprint me{kinematics::Footprint::from(car.car_params()), x.x_m,
                                         x.y_m, x.theta_rad};
    touches_other += there(now) && kinematics::footprints_overlap(me, other_box) ? 1 : 0;
    if (car.dodging() && dodge_start_s < 0.0) {
      dodge_start_s = now;
    }
  };
  const DodgeRun run = drive(city, *trip, world, 600.0, others, watch);
  EXPECT_TRUE(run.arrived);
  EXPECT_EQ(run.obstacle_contacts, 0);
  EXPECT_EQ(touches_other, 0);
  EXPECT_GT(run.counters.dodges_deferred, 0) << "it waited for the other car";
  EXPECT_GE(dodge_start_s, gone_s) << "the first dodge came after the other car had gone";
  EXPECT_GE(run.counters.dodges_completed, 1);
}

// A car coming the other way at 10 m/s in the opposite lane, 70 m beyond the parked car when
// ours comes within 30 m of it: ours does not start its escape into that car's path, never
// touches it, and dodges after it has passed.
TEST(Dodge, LetsAnOncomingCarPassFirst)
{
  const map::CityMap & city = grid4();
  const auto obstacles = all_obstacles(city);
  const auto world = shapes(obstacles);
  const auto scene = one_obstacle_trip(city, obstacles);
  ASSERT_TRUE(scene);
  const scenario::Trip * trip = &scene->trip;
  const scenario::StaticObstacle * obstacle = &scene->obstacle;
  const core::Vec2 along{std::cos(obstacle->heading_rad), std::sin(obstacle->heading_rad)};
  const core::Vec2 left{-along.y(), along.x()};
  double near_s = -1.0;
  const auto offset = [&](double now) {  // its position along the lane from the parked car
    return near_s < 0.0 ? 70.0 : 70.0 - 10.0 * (now - near_s);
  };
  const auto pose = [&](double now) { return obstacle->centre + 4.0 * left + offset(now) * along; };
  const double theta = core::wrap_angle(obstacle->heading_rad + core::kPi);
  const auto others = [&](double now) {
    wire::VehicleState other;
    other.vehicle_id = 999;
    other.kind = wire::VehicleKind::KIND_AGENT;
    other.state = wire::LayerState::STATE_FREE;
    const core::Vec2 at = pose(now);
    other.x_m = at.x();
    other.y_m = at.y();
    other.theta_rad = theta;
    other.v_mps = 10.0;
    other.length_m = 4.0;
    other.width_m = 1.8;
    return std::vector<wire::VehicleState>{other};
  };
  int touches_other = 0;
  double dodge_start_s = -1.0;
  const auto watch = [&](const Onboard & car, double now) {
    const auto & x = car.car_state();
    if (near_s < 0.0 && (x.position() - obstacle->centre).norm() < 30.0) {
      near_s = now;
    }
    const kinematics::PlacedFootprint me{kinematics::Footprint::from(car.car_params()), x.x_m,
                                         x.y_m, x.theta_rad};
    // 0.1 m grown on each side: it drives 2.8 m left of our lane centre, 1 m from our side.
    touches_other +=
      kinematics::footprints_overlap(me, sensing::box(pose(now), theta, 4.0, 1.8), 0.1) ? 1 : 0;
    if (car.dodging() && dodge_start_s < 0.0) {
      dodge_start_s = now;
    }
  };
  const DodgeRun run = drive(city, *trip, world, 600.0, others, watch);
  EXPECT_TRUE(run.arrived);
  EXPECT_EQ(run.obstacle_contacts, 0);
  EXPECT_EQ(touches_other, 0);
  EXPECT_GT(run.counters.dodges_deferred, 0);
  ASSERT_GE(dodge_start_s, 0.0);
  EXPECT_LT(offset(dodge_start_s), 0.0) << "the oncoming car had passed the parked car";
}

// Three lanes closed on the built-in city (50 m sensor: 11.75 m of sight), and the default
// fleet's trips that run through one: each such car sees a barrier before it commits to the
// crossroad, replans around it with D* Lite (a new route version without that lane), never
// touches a barrier, keeps every bound and arrives on a route without closed lanes.
TEST(Reroute, AroundLanesClosedAtTheirMouth)
{
  const map::CityMap & city = grid4();
  scenario::ScenarioParams p;
  p.vehicles = 15;
  const auto trips = scenario::make_trips(city, p);
  scenario::ObstacleParams op;
  op.closure_sight_m = 11.75;  // runtime::load_fleet's bound for a 50 m sensor
  op.closures = 3;
  const auto closures = scenario::place_obstacles(city, op, trips);
  std::set<std::uint32_t> closure_lanes;
  for (const auto & o : closures) {
    closure_lanes.insert(o.tg_edge);
  }
  const auto world = shapes(closures);
  int met = 0;
  for (const auto & trip : trips) {
    const int closed_on_route = obstacles_on_route(trip, closures);
    if (closed_on_route == 0) {
      continue;
    }
    SCOPED_TRACE("vehicle " + std::to_string(trip.vehicle_id));
    std::uint32_t route_seq = 0;
    std::vector<std::uint32_t> final_route;
    std::set<std::uint32_t> closed;
    std::string cut_off;
    double last_s = 0.0;
    double last_v = 0.0;
    const auto watch = [&](const Onboard & car, double) {
      route_seq = car.route_seq();
      final_route = car.route_message(0.0).edges;
      closed = car.closed_lanes();
      cut_off = car.cut_off();
      last_s = car.s_m();
      last_v = car.v_mps();
    };
    const DodgeRun run = drive(city, trip, world, 600.0, {}, watch, 50.0);
    EXPECT_TRUE(run.arrived) << "at s = " << last_s << " m, " << last_v << " m/s; cut off: '"
                             << cut_off << "'";
    EXPECT_EQ(run.bound_violations, 0);
    EXPECT_EQ(run.obstacle_contacts, 0);
    EXPECT_EQ(run.counters.dodges, 0) << "a closed lane is no dodge";
    EXPECT_GE(run.counters.replans, 1);
    EXPECT_EQ(route_seq, 1U + static_cast<std::uint32_t>(run.counters.replans));
    EXPECT_FALSE(closed.empty());
    for (const auto e : closed) {
      EXPECT_EQ(closure_lanes.count(e), 1U) << "lane " << e << " seen closed is closed";
    }
    for (const auto e : final_route) {
      EXPECT_EQ(closure_lanes.count(e), 0U) << "the final route avoids closed lane " << e;
    }
    ++met;
    std::printf("vehicle %u: %d closed lanes on its route, %d replans, trip %.1f s (free flow "
                "%.1f s)\n", trip.vehicle_id, closed_on_route, run.counters.replans, run.trip_s,
                run.free_flow_s);
  }
  EXPECT_GE(met, 2);
}

}  // namespace
}  // namespace coopnav::vehicle::test
