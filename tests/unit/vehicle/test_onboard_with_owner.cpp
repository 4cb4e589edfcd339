// A car alone on its trip with the real crossroad owner (CrossroadOwner), messages delivered
// at once: it gets through every crossroad. The onboard tests' SlotGranter gives 30 s
// windows; the owner sizes a window to the car's fastest crossing plus a pad, so the car's
// own model of its crossing must leave it a moment to go inside the owner's window.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "coopnav/infrastructure/crossroad_owner.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/vehicle/onboard.hpp"
#include "onboard_harness.hpp"
#include "shared_maps.hpp"

namespace coopnav::vehicle::test
{
namespace
{

constexpr double kDt = 0.05;

struct Drive
{
  bool arrived{false};
  double trip_s{0.0};
  double free_flow_s{0.0};
  int slots_given_up{0};
};

Drive drive_with_owner(const map::CityMap & city, scenario::Trip trip, double max_s)
{
  trip.depart_s = 0.0;
  Onboard car(city, trip, OnboardParams{});
  const auto crossroads = crossroads_passed(car);
  infrastructure::CrossroadOwner owner(0, crossroads, infrastructure::OwnerParams{});
  own_all(car);
  for (int k = 0; k < static_cast<int>(max_s / kDt) && !car.ended(); ++k) {
    const double now = k * kDt;
    owner.on_route(car.route_message(now));
    owner.on_state(car.state_message(now), now);
    const auto out = owner.step(now);
    for (const auto & order : out.orders) {
      if (const auto ack = car.on_order(order, now)) {
        owner.on_ack(*ack, now);
      }
    }
    for (const auto & table : out.slots) {
      car.on_slots(table, now);
    }
    car.step(now, kDt);
    for (const auto & r : car.take_releases()) {
      owner.on_release(r);
    }
  }
  return {car.ended(), car.arrival_s() - car.departure_s(), car.free_flow_s(),
          car.counters().slots_given_up};
}

}  // namespace

// The agents of a 50-vehicle Krems fleet (seed 2, routes up to 300 m, as `deploy/experiment
// --n 50 --set fleet.max_route_m=300`), each alone with the owner. Vehicle 29 starts 0.95 m
// (along its itinerary, 0.19 m along its corridor) before crossroad 81's region: before the
// owner sized crossings from a shorter run-up it never went (115 slots given back).
TEST(OnboardWithOwner, EveryAgentAloneMeetsTheOwnersSlotsOnKrems)
{
  const std::string path = coopnav::testing::shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  scenario::ScenarioParams p;
  p.vehicles = 50;
  p.seed = 2;
  p.max_route_m = 300.0;
  int agents = 0;
  int given_up = 0;
  for (const auto & trip : scenario::make_trips(city, p)) {
    if (trip.dynamic_obstacle) {
      continue;
    }
    SCOPED_TRACE("vehicle " + std::to_string(trip.vehicle_id));
    const Drive d = drive_with_owner(city, trip, 300.0);
    EXPECT_TRUE(d.arrived) << "gave its slots back " << d.slots_given_up << " times";
    agents += 1;
    given_up += d.slots_given_up;
  }
  // Not asserted: alone, cars still give a slot back now and then (measured: 35 times for
  // 37 agents), which costs them time, not safety.
  std::printf("%d agents alone with the owner gave %d slots back\n", agents, given_up);
}

}  // namespace coopnav::vehicle::test
