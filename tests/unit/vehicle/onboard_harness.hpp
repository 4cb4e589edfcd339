#ifndef COOPNAV__TESTS__ONBOARD_HARNESS_HPP_
#define COOPNAV__TESTS__ONBOARD_HARNESS_HPP_

// What the onboard tests play instead of the infrastructure: an owner of every crossroad and
// a granter of slots.
#include <cstdint>
#include <vector>

#include "coopnav/map/city_map.hpp"
#include "coopnav/priority/travel_time.hpp"
#include "coopnav/vehicle/onboard.hpp"
#include "wire_samples.hpp"

namespace coopnav::vehicle::test
{

// Owner 0 owns every crossroad of the car's itinerary for the whole test: cars take orders and slots only from the
// crossroad's current owner.
inline void own_all(Onboard & car, std::uint32_t owner = 0)
{
  std::vector<std::uint32_t> crossroads;
  for (const auto & pass : car.itinerary().crossroads()) {
    crossroads.push_back(pass.node);
  }
  car.on_ownership(coopnav::testing::heartbeat(owner, 1, 0.0, crossroads, 1e9));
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

// A stand-in for the crossroad owners: once the car is within 40 m of its next crossroad and
// holds no slot there, a slot opening at its earliest arrival (as an owner computes it, at
// full acceleration) for 30 s. A slot given back is granted again the same way.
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
      if (to_entry < 40.0 && held != pass.node) {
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
        slot.t_exit_s = slot.t_entry_s + 30.0;
        a.slots.push_back(slot);
        car.on_slots(a, now_s);
      }
      return;  // only the next crossroad
    }
  }

private:
  std::uint64_t seq_{0};
};

}  // namespace coopnav::vehicle::test

#endif  // COOPNAV__TESTS__ONBOARD_HARNESS_HPP_
