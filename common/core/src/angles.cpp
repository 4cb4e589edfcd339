#include "coopnav/core/angles.hpp"

#include <cmath>

namespace coopnav::core
{

double wrap_angle(double angle_rad)
{
  double a = std::fmod(angle_rad + kPi, 2.0 * kPi);
  if (a <= 0.0) {
    a += 2.0 * kPi;
  }
  return a - kPi;
}

double angle_diff(double a_rad, double b_rad) { return wrap_angle(a_rad - b_rad); }

}  // namespace coopnav::core
