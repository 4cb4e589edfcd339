#include "coopnav/tiji/corridor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "coopnav/core/angles.hpp"

namespace coopnav::tiji
{

Corridor::Corridor(std::vector<core::Vec2> centreline, double lane_width_m)
: Corridor(centreline, std::vector<double>(centreline.size(), lane_width_m))
{
}

Corridor::Corridor(std::vector<core::Vec2> centreline, std::vector<double> lane_widths_m)
: points_(std::move(centreline)), widths_(std::move(lane_widths_m))
{
  if (points_.size() < 2 || widths_.size() != points_.size()) {
    throw std::invalid_argument("Corridor needs >= 2 points and one width per point");
  }
  cumulative_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const double d = (points_[i] - points_[i - 1]).norm();
    if (d <= 0.0) {
      throw std::invalid_argument("Corridor points must be distinct");
    }
    cumulative_[i] = cumulative_[i - 1] + d;
  }
  seg_heading_.resize(points_.size() - 1);
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const core::Vec2 d = points_[i + 1] - points_[i];
    const double h = std::atan2(d.y(), d.x());
    // Unwrapped so that interpolating between neighbours never jumps by 2 pi.
    seg_heading_[i] = i == 0 ? h : seg_heading_[i - 1] + core::angle_diff(h, seg_heading_[i - 1]);
  }
}

std::size_t Corridor::segment_at(double s_m) const
{
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s_m);
  const auto idx = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, it - cumulative_.begin() - 1));
  return std::min(idx, points_.size() - 2);
}

core::Vec2 Corridor::position(double s_m) const
{
  const double s = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s);
  const double len = cumulative_[i + 1] - cumulative_[i];
  const double t = (s - cumulative_[i]) / len;
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

double Corridor::heading_rad(double s_m) const
{
  const double s = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s);
  const double mid = 0.5 * (cumulative_[i] + cumulative_[i + 1]);
  std::size_t j = i;
  if (s < mid && i > 0) {
    j = i - 1;
  } else if (s >= mid && i + 2 < points_.size()) {
    j = i + 1;
  }
  if (j == i) {
    return core::wrap_angle(seg_heading_[i]);
  }
  const std::size_t a = std::min(i, j);
  const std::size_t b = std::max(i, j);
  const double ma = 0.5 * (cumulative_[a] + cumulative_[a + 1]);
  const double mb = 0.5 * (cumulative_[b] + cumulative_[b + 1]);
  const double t = (s - ma) / (mb - ma);
  return core::wrap_angle(seg_heading_[a] + t * (seg_heading_[b] - seg_heading_[a]));
}

double Corridor::curvature_1pm(double s_m) const
{
  const double s = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s);
  const double mid = 0.5 * (cumulative_[i] + cumulative_[i + 1]);
  std::size_t a = i;
  std::size_t b = i;
  if (s < mid && i > 0) {
    a = i - 1;
  } else if (s >= mid && i + 2 < points_.size()) {
    b = i + 1;
  }
  if (a == b) {
    return 0.0;
  }
  const double ma = 0.5 * (cumulative_[a] + cumulative_[a + 1]);
  const double mb = 0.5 * (cumulative_[b] + cumulative_[b + 1]);
  return (seg_heading_[b] - seg_heading_[a]) / (mb - ma);
}

double Corridor::max_abs_curvature_1pm(double s_from_m, double s_to_m) const
{
  const double lo = std::clamp(std::min(s_from_m, s_to_m), 0.0, length_m());
  const double hi = std::clamp(std::max(s_from_m, s_to_m), 0.0, length_m());
  double k = std::max(std::abs(curvature_1pm(lo)), std::abs(curvature_1pm(hi)));
  // Curvature is piecewise constant between segment midpoints: visit each midpoint in range.
  for (std::size_t i = segment_at(lo); i + 1 < points_.size(); ++i) {
    const double mid = 0.5 * (cumulative_[i] + cumulative_[i + 1]);
    if (mid > hi) {
      break;
    }
    k = std::max(k, std::abs(curvature_1pm(mid + 1e-9)));
  }
  return k;
}

double Corridor::lane_width_m(double s_m) const
{
  const double s = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s);
  const double t = (s - cumulative_[i]) / (cumulative_[i + 1] - cumulative_[i]);
  return widths_[i] + t * (widths_[i + 1] - widths_[i]);
}

Corridor::Projection Corridor::project(const core::Vec2 & p) const
{
  return project(p, -std::numeric_limits<double>::infinity(),
                 std::numeric_limits<double>::infinity());
}

Corridor::Projection Corridor::project(const core::Vec2 & p, double s_lo_m, double s_hi_m) const
{
  const std::size_t last = points_.size() - 2;
  const std::size_t i0 = s_lo_m <= 0.0 ? 0 : segment_at(s_lo_m);
  const std::size_t i1 = s_hi_m >= length_m() ? last : segment_at(s_hi_m);
  double best_d2 = std::numeric_limits<double>::infinity();
  Projection best;
  for (std::size_t i = i0; i <= i1; ++i) {
    const core::Vec2 a = points_[i];
    const core::Vec2 d = points_[i + 1] - a;
    const double len2 = d.squaredNorm();
    double t = (p - a).dot(d) / len2;
    // Open ends: the first and last segments extend as straight lines.
    const double t_lo = i == 0 ? -std::numeric_limits<double>::infinity() : 0.0;
    const double t_hi = i == last ? std::numeric_limits<double>::infinity() : 1.0;
    t = std::clamp(t, t_lo, t_hi);
    const core::Vec2 q = a + t * d;
    const double d2 = (p - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      const double len = std::sqrt(len2);
      best.s_m = cumulative_[i] + t * len;
      const core::Vec2 r = p - q;
      const double cross = d.x() * r.y() - d.y() * r.x();
      best.lateral_m = cross >= 0.0 ? std::sqrt(d2) : -std::sqrt(d2);
    }
  }
  return best;
}

bool Corridor::contains_footprint(const kinematics::Footprint & footprint, double x_m, double y_m,
                                  double theta_rad, double s_hint_m, double margin_m) const
{
  // Every footprint point projects within this window of the rear axle's arc length, unless
  // the lane bends back on itself within a car length (not a road).
  const double slack = footprint.width_m + 1.0;
  const double lo = s_hint_m - footprint.rear_axle_offset_m - slack;
  const double hi = s_hint_m + footprint.length_m - footprint.rear_axle_offset_m + slack;
  const core::Vec2 o{x_m, y_m};
  const core::Vec2 f{std::cos(theta_rad), std::sin(theta_rad)};
  const core::Vec2 l{-f.y(), f.x()};
  const double rear = -footprint.rear_axle_offset_m;
  const double half = 0.5 * footprint.width_m;
  // The lane edge can bulge between two corners on the inside of a curve: sample the long
  // sides (5 points each) rather than the corners only. The short sides cannot leave a lane
  // that is wider than the car unless one of their corners does.
  constexpr int kSamples = 5;
  for (int k = 0; k < kSamples; ++k) {
    const double along = rear + footprint.length_m * k / (kSamples - 1);
    for (const double side : {-half, half}) {
      const core::Vec2 p = o + along * f + side * l;
      const Projection pr = project(p, lo, hi);
      if (std::abs(pr.lateral_m) > 0.5 * lane_width_m(pr.s_m) - margin_m) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace coopnav::tiji
