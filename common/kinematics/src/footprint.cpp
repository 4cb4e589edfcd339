#include "coopnav/kinematics/footprint.hpp"

#include <cmath>

namespace coopnav::kinematics
{

std::array<core::Vec2, 4> Footprint::corners(double x_m, double y_m, double theta_rad) const
{
  const core::Vec2 o{x_m, y_m};
  const core::Vec2 f{std::cos(theta_rad), std::sin(theta_rad)};
  const core::Vec2 l{-f.y(), f.x()};
  const double rear = -rear_axle_offset_m;
  const double front = length_m - rear_axle_offset_m;
  const double half = 0.5 * width_m;
  return {o + rear * f - half * l, o + front * f - half * l, o + front * f + half * l,
          o + rear * f + half * l};
}

core::Vec2 Footprint::centre(double x_m, double y_m, double theta_rad) const
{
  const double c = 0.5 * length_m - rear_axle_offset_m;
  return {x_m + c * std::cos(theta_rad), y_m + c * std::sin(theta_rad)};
}

bool Footprint::contains(double x_m, double y_m, double theta_rad, const core::Vec2 & point) const
{
  const core::Vec2 d = point - core::Vec2{x_m, y_m};
  const double along = d.x() * std::cos(theta_rad) + d.y() * std::sin(theta_rad);
  const double across = -d.x() * std::sin(theta_rad) + d.y() * std::cos(theta_rad);
  return along >= -rear_axle_offset_m && along <= length_m - rear_axle_offset_m &&
         std::abs(across) <= 0.5 * width_m;
}

}  // namespace coopnav::kinematics
