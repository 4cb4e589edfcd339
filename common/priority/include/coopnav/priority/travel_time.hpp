#ifndef COOPNAV__PRIORITY__TRAVEL_TIME_HPP_
#define COOPNAV__PRIORITY__TRAVEL_TIME_HPP_

namespace coopnav::priority
{

/// Time and end speed to cover a distance as fast as the bounds allow.
struct Travel
{
  double time_s{0.0};
  double end_speed_mps{0.0};
};

/// Covering `distance_m` from speed `v0` with full acceleration `a_max` up to `v_max`, then
/// cruising: the earliest arrival the vehicle's bounds allow (no obstacle ahead).
/// \pre distance >= 0, a_max > 0, v_max > 0; v0 is clamped to [0, v_max].
Travel fastest_travel(double distance_m, double v0_mps, double v_max_mps, double a_max_mps2);

/// Same, arriving no faster than `v_end_max_mps` (a turn ahead: the vehicle's speed laws
/// brake to its bound before it): full acceleration a_max, cruise at v_max, then braking at
/// `b_max_mps2` to the end bound. A vehicle too fast to brake to it over the distance brakes
/// all the way (end_speed_mps is then above the bound). Never earlier than fastest_travel.
/// \pre distance >= 0, a_max, b_max, v_max > 0; v0 is clamped to [0, v_max].
Travel fastest_travel(double distance_m, double v0_mps, double v_max_mps, double a_max_mps2,
                      double v_end_max_mps, double b_max_mps2);

}  // namespace coopnav::priority

#endif  // COOPNAV__PRIORITY__TRAVEL_TIME_HPP_
