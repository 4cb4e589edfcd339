#ifndef COOPNAV__TESTS__ONBOARD_HARNESS_HPP_
#define COOPNAV__TESTS__ONBOARD_HARNESS_HPP_

// What the onboard tests play instead of the infrastructure: an owner of every crossroad and
// a granter of slots.
#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "coopnav/map/city_map.hpp"
#include "coopnav/priority/travel_time.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/vehicle/onboard.hpp"
#include "wire_samples.hpp"

namespace coopnav::vehicle::test
{

// A trip along these lanes (a route as a fleet run's protocol records it), departing at depart_s.
inline scenario::Trip trip_along(const map::CityMap & city, std::uint32_t id,
                                 const std::vector<std::uint32_t> & edges, double depart_s, bool dynamic)
{
  scenario::Trip t;
  t.vehicle_id = id;
  t.dynamic_obstacle = dynamic;
  t.start_edge = edges.front();
  t.goal_edge = edges.back();
  t.route.nodes = {city.tg().edge(edges.front()).from};
  for (const std::uint32_t e : edges) {
    t.route.edges.push_back(e);
    t.route.nodes.push_back(city.tg().edge(e).to);
    t.route.cost_m += city.tg().edge(e).length_m;
  }
  t.depart_s = depart_s;
  t.v_max_mps = 9.5;
  return t;
}

// The crossroads the car's itinerary passes, in driving order.
inline std::vector<std::uint32_t> crossroads_passed(const Onboard & car)
{
  std::vector<std::uint32_t> crossroads;
  for (const auto & pass : car.itinerary().crossroads()) {
    crossroads.push_back(pass.node);
  }
  return crossroads;
}

// Owner 0 owns every crossroad of the car's itinerary for the whole test: cars take orders and slots only from the
// crossroad's current owner.
inline void own_all(Onboard & car, std::uint32_t owner = 0)
{
  car.on_ownership(coopnav::testing::heartbeat(owner, 1, 0.0, crossroads_passed(car), 1e9));
}

// Owner 0 owns every crossroad of the city: for a car that may change its route.
inline void own_city(Onboard & car, const map::CityMap & city, std::uint32_t owner = 0)
{
  std::vector<std::uint32_t> crossroads;
  for (std::uint32_t n = 0; n < city.tg().num_nodes(); ++n) {
    if (city.tg().node(n).is_crossroad()) {
      crossroads.push_back(n);
    }
  }
  car.on_ownership(coopnav::testing::heartbeat(owner, 1, 0.0, crossroads, 1e9));
}

// A stand-in for the crossroad owners: for every crossroad within 40 m ahead that the car
// does not report holding a slot for (owners order every car in range, and a car decides two
// crossroads a few metres apart together), a slot opening at its earliest arrival (as an owner
// computes it, at full acceleration, along the itinerary) for 30 s. Like an owner's, a slot
// stays as given until it has lapsed (the car entered neither within 2 s of its opening, or
// gave it back): then it is granted again the same way.
class SlotGranter
{
public:
  void before_step(Onboard & car, double now_s)
  {
    const auto & passes = car.itinerary().crossroads();
    const auto held = car.state_message(now_s).crossroad_id;
    for (const auto & pass : passes) {
      const double to_entry = pass.entry_s_m - (car.s_m() + 0.5 * car.car_params().length_m);
      if (to_entry <= 0.0) {
        continue;
      }
      if (to_entry >= 40.0) {
        return;
      }
      const auto given = opens_s_.find(pass.node);
      if (held == pass.node || (given != opens_s_.end() && now_s <= given->second + kLapseS &&
                                held != wire::kNone)) {
        continue;
      }
      wire::SlotAssignment a;
      a.crossroad_id = pass.node;
      a.owner_id = 0;
      a.order_seq = ++seq_;
      a.stamp_s = now_s;
      wire::Slot slot;
      slot.vehicle_id = car.id();
      slot.t_entry_s = now_s + priority::fastest_travel(to_entry, car.v_mps(),
                                                        car.car_params().v_max_mps,
                                                        car.car_params().a_max_mps2)
                                 .time_s;
      const auto late = opens_no_earlier_.find(pass.node);
      if (late != opens_no_earlier_.end()) {
        slot.t_entry_s = std::max(slot.t_entry_s, late->second);
      }
      slot.t_exit_s = slot.t_entry_s + 30.0;
      a.slots.push_back(slot);
      car.on_slots(a, now_s);
      opens_s_[pass.node] = slot.t_entry_s;
    }
  }

  /// The crossroad's slots open no earlier than t_s (another car's slot comes first).
  void hold_back(std::uint32_t crossroad, double t_s) { opens_no_earlier_[crossroad] = t_s; }

private:
  static constexpr double kLapseS = 2.0;
  std::uint64_t seq_{0};
  std::map<std::uint32_t, double> opens_s_;
  std::map<std::uint32_t, double> opens_no_earlier_;
};

}  // namespace coopnav::vehicle::test

#endif  // COOPNAV__TESTS__ONBOARD_HARNESS_HPP_
