#include "coopnav/sensing/range_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace coopnav::sensing
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

Shape box(const core::Vec2 & centre, double heading_rad, double length_m, double width_m)
{
  return Shape{kinematics::Footprint{length_m, width_m, 0.5 * length_m}, centre.x(), centre.y(),
               heading_rad};
}

double ray_distance(const core::Vec2 & origin, const core::Vec2 & dir, const Shape & shape)
{
  // Slab test in the rectangle's own frame (x along its heading, from its rear edge).
  const double c = std::cos(shape.theta_rad);
  const double s = std::sin(shape.theta_rad);
  const core::Vec2 d = origin - core::Vec2{shape.x_m, shape.y_m};
  const core::Vec2 o{c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
  const core::Vec2 u{c * dir.x() + s * dir.y(), -s * dir.x() + c * dir.y()};
  const double lo[2] = {-shape.body.rear_axle_offset_m, -0.5 * shape.body.width_m};
  const double hi[2] = {shape.body.length_m - shape.body.rear_axle_offset_m,
                        0.5 * shape.body.width_m};
  double t0 = 0.0;
  double t1 = kInf;
  for (int k = 0; k < 2; ++k) {
    if (std::abs(u[k]) < 1e-12) {
      if (o[k] < lo[k] || o[k] > hi[k]) {
        return kInf;
      }
      continue;
    }
    double a = (lo[k] - o[k]) / u[k];
    double b = (hi[k] - o[k]) / u[k];
    if (a > b) {
      std::swap(a, b);
    }
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) {
      return kInf;
    }
  }
  return t0;
}

RangeSensor::RangeSensor(RangeSensorParams params) : params_(params)
{
  if (params_.rays < 1 || !(params_.range_m > 0.0) || params_.fov_rad < 0.0 ||
      params_.noise_sd_m < 0.0) {
    throw std::invalid_argument("RangeSensorParams: rays >= 1, range > 0, fov >= 0, noise >= 0");
  }
}

Scan RangeSensor::scan(const core::Vec2 & origin, double heading_rad,
                       const std::vector<Shape> & world, std::mt19937 & rng) const
{
  Scan out;
  out.origin = origin;
  out.heading_rad = heading_rad;
  out.range_m = params_.range_m;
  // Only shapes whose bounding circle comes within range can be hit.
  std::vector<const Shape *> near;
  for (const auto & shape : world) {
    const double reach = std::hypot(shape.body.length_m, shape.body.width_m);
    const core::Vec2 centre = shape.body.centre(shape.x_m, shape.y_m, shape.theta_rad);
    if ((centre - origin).norm() <= params_.range_m + reach) {
      near.push_back(&shape);
    }
  }
  std::normal_distribution<double> noise(0.0, params_.noise_sd_m);
  const int n = params_.rays;
  for (int k = 0; k < n; ++k) {
    const double rel = n == 1 ? 0.0 : -0.5 * params_.fov_rad + params_.fov_rad * k / (n - 1);
    const core::Vec2 dir{std::cos(heading_rad + rel), std::sin(heading_rad + rel)};
    double best = kInf;
    for (const Shape * shape : near) {
      best = std::min(best, ray_distance(origin, dir, *shape));
    }
    const bool hit = best <= params_.range_m;
    double range = hit ? best : params_.range_m;
    if (hit && params_.noise_sd_m > 0.0) {
      range = std::clamp(range + noise(rng), 0.0, params_.range_m);
    }
    out.angles_rad.push_back(rel);
    out.ranges_m.push_back(range);
    out.hit.push_back(hit);
  }
  return out;
}

}  // namespace coopnav::sensing
