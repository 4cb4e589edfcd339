#include "coopnav/priority/travel_time.hpp"

#include <algorithm>
#include <cmath>

namespace coopnav::priority
{

Travel fastest_travel(double distance_m, double v0_mps, double v_max_mps, double a_max_mps2)
{
  const double v0 = std::clamp(v0_mps, 0.0, v_max_mps);
  const double d = std::max(0.0, distance_m);
  const double accel_distance = (v_max_mps * v_max_mps - v0 * v0) / (2.0 * a_max_mps2);
  if (d <= accel_distance) {
    const double v_end = std::sqrt(v0 * v0 + 2.0 * a_max_mps2 * d);
    return {(v_end - v0) / a_max_mps2, v_end};
  }
  return {(v_max_mps - v0) / a_max_mps2 + (d - accel_distance) / v_max_mps, v_max_mps};
}

Travel fastest_travel(double distance_m, double v0_mps, double v_max_mps, double a_max_mps2,
                      double v_end_max_mps, double b_max_mps2)
{
  const double v0 = std::clamp(v0_mps, 0.0, v_max_mps);
  const double d = std::max(0.0, distance_m);
  const double v_e = std::clamp(v_end_max_mps, 0.0, v_max_mps);
  if (v0 >= v_e) {
    const double brake_distance = (v0 * v0 - v_e * v_e) / (2.0 * b_max_mps2);
    if (d <= brake_distance) {
      const double v_end = std::sqrt(std::max(0.0, v0 * v0 - 2.0 * b_max_mps2 * d));
      return {(v0 - v_end) / b_max_mps2, v_end};
    }
  } else if (d <= (v_e * v_e - v0 * v0) / (2.0 * a_max_mps2)) {
    return fastest_travel(d, v0, v_max_mps, a_max_mps2);  // never reaches the bound
  }
  // Accelerate to the peak speed, cruise, brake to v_e: the peak from the distance.
  const double a = a_max_mps2;
  const double b = b_max_mps2;
  const double v_peak = std::min(
    v_max_mps, std::sqrt((2.0 * d * a * b + b * v0 * v0 + a * v_e * v_e) / (a + b)));
  const double d_acc = (v_peak * v_peak - v0 * v0) / (2.0 * a);
  const double d_dec = (v_peak * v_peak - v_e * v_e) / (2.0 * b);
  const double cruise = std::max(0.0, d - d_acc - d_dec);
  return {(v_peak - v0) / a + (v_peak - v_e) / b + (v_peak > 0.0 ? cruise / v_peak : 0.0), v_e};
}

}  // namespace coopnav::priority
