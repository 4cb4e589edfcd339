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

}  // namespace coopnav::priority
