#include "coopnav/kinematics/footprint.hpp"

#include <algorithm>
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

bool footprints_overlap(const PlacedFootprint & a, const PlacedFootprint & b, double margin_m)
{
  auto grown = [margin_m](const PlacedFootprint & p) {
    Footprint f = p.body;
    f.length_m += 2.0 * margin_m;
    f.width_m += 2.0 * margin_m;
    f.rear_axle_offset_m += margin_m;
    return f.corners(p.x_m, p.y_m, p.theta_rad);
  };
  const auto ca = grown(a);
  const auto cb = grown(b);
  const double axes_theta[4] = {a.theta_rad, a.theta_rad + M_PI_2, b.theta_rad,
                                b.theta_rad + M_PI_2};
  for (const double th : axes_theta) {
    const core::Vec2 axis{std::cos(th), std::sin(th)};
    double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
    for (int i = 0; i < 4; ++i) {
      const double pa = ca[i].dot(axis);
      const double pb = cb[i].dot(axis);
      amin = std::min(amin, pa);
      amax = std::max(amax, pa);
      bmin = std::min(bmin, pb);
      bmax = std::max(bmax, pb);
    }
    if (amax < bmin || bmax < amin) {
      return false;
    }
  }
  return true;
}

}  // namespace coopnav::kinematics
