#ifndef COOPNAV__CORE__ANGLES_HPP_
#define COOPNAV__CORE__ANGLES_HPP_

namespace coopnav::core
{

constexpr double kPi = 3.14159265358979323846;

/// Wraps an angle to (-pi, pi].
double wrap_angle(double angle_rad);

/// Smallest signed difference a - b, wrapped to (-pi, pi].
double angle_diff(double a_rad, double b_rad);

constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace coopnav::core

#endif  // COOPNAV__CORE__ANGLES_HPP_
