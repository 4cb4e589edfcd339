#include "coopnav/map/itinerary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "coopnav/core/angles.hpp"

namespace coopnav::map
{
namespace
{
constexpr double kSamePointM = 1e-9;
}

Itinerary::Itinerary(const CityMap & city, const Route & route) : route_(route)
{
  const TopologicalGraph & tg = city.tg();
  const GeometricGraph & gg = city.gg();
  if (route.edges.empty()) {
    if (!route.nodes.empty()) {
      points_.push_back(tg.node(route.nodes.front()).position);
    }
    finish();
    return;
  }
  double s = 0.0;
  auto append = [&](const core::Vec2 & p, double width_m) {
    if (!points_.empty()) {
      const double d = (p - points_.back()).norm();
      if (d <= kSamePointM) {
        return;
      }
      s += d;
      width_.push_back(width_m);
    }
    points_.push_back(p);
    s_.push_back(s);
  };
  for (std::size_t i = 0; i < route.edges.size(); ++i) {
    const TgEdge & e = tg.edge(route.edges[i]);
    if (i > 0) {
      CrossroadPass pass;
      pass.node = route.nodes[i];
      pass.in_edge = route.edges[i - 1];
      pass.out_edge = route.edges[i];
      pass.entry_s_m = s;
      append(gg.node(e.gg_nodes.front()).position, e.width_m);  // the straight connector
      pass.exit_s_m = s;
      pass.s_m = 0.5 * (pass.entry_s_m + pass.exit_s_m);
      const LaneCrossroadLimits & in_lim = city.crossroad_limits(pass.in_edge);
      const LaneCrossroadLimits & out_lim = city.crossroad_limits(pass.out_edge);
      pass.stop_s_m = pass.entry_s_m - in_lim.stop_setback_m;
      pass.clear_s_m = pass.exit_s_m + out_lim.clear_advance_m;
      pass.limits_capped = in_lim.stop_capped || out_lim.clear_capped;
      crossroads_.push_back(pass);
    }
    LaneStretch lane{route.edges[i], e.street, e.forward, s, s};
    for (const std::uint32_t n : e.gg_nodes) {
      append(gg.node(n).position, e.width_m);
    }
    lane.end_s_m = s;
    lanes_.push_back(lane);
  }
  s_.clear();  // recomputed by finish() from the same points
  finish();
}

Itinerary Itinerary::from_polyline(std::vector<core::Vec2> points, double lane_width_m,
                                   std::vector<CrossroadPass> crossroads,
                                   std::vector<LaneStretch> lanes)
{
  Itinerary it;
  for (const auto & p : points) {
    if (it.points_.empty() || (p - it.points_.back()).norm() > kSamePointM) {
      it.points_.push_back(p);
    }
  }
  if (it.points_.size() >= 2) {
    it.width_.assign(it.points_.size() - 1, lane_width_m);
  }
  it.crossroads_ = std::move(crossroads);
  for (CrossroadPass & c : it.crossroads_) {
    if (std::isnan(c.stop_s_m)) {
      c.stop_s_m = c.entry_s_m;
    }
    if (std::isnan(c.clear_s_m)) {
      c.clear_s_m = c.exit_s_m;
    }
  }
  it.lanes_ = std::move(lanes);
  it.finish();
  return it;
}

void Itinerary::finish()
{
  const std::size_t n = points_.size();
  s_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    s_[i] = s_[i - 1] + (points_[i] - points_[i - 1]).norm();
  }
  if (width_.size() + 1 != n && n >= 2) {
    width_.resize(n - 1, width_.empty() ? 0.0 : width_.back());
  }
  // Discrete curvature: the turn at a vertex over the mean length of its two pieces, so that
  // the integral of curvature() over the itinerary equals the total change of heading.
  vertex_kappa_.assign(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const core::Vec2 d0 = points_[i] - points_[i - 1];
    const core::Vec2 d1 = points_[i + 1] - points_[i];
    const double turn =
      core::angle_diff(std::atan2(d1.y(), d1.x()), std::atan2(d0.y(), d0.x()));
    vertex_kappa_[i] = turn / (0.5 * (d0.norm() + d1.norm()));
  }
  std::sort(crossroads_.begin(), crossroads_.end(),
            [](const CrossroadPass & a, const CrossroadPass & b) { return a.s_m < b.s_m; });
}

std::size_t Itinerary::piece_at(double s_m) const
{
  if (s_.size() < 2) {
    return 0;
  }
  const auto it = std::upper_bound(s_.begin(), s_.end(), s_m);
  const std::size_t i = it == s_.begin() ? 0 : static_cast<std::size_t>(it - s_.begin()) - 1;
  return std::min(i, s_.size() - 2);
}

core::Vec2 Itinerary::position(double s_m) const
{
  if (points_.empty()) {
    return core::Vec2::Zero();
  }
  if (points_.size() == 1) {
    return points_.front();
  }
  s_m = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = piece_at(s_m);
  const double t = (s_m - s_[i]) / (s_[i + 1] - s_[i]);
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

double Itinerary::heading_rad(double s_m) const
{
  if (points_.size() < 2) {
    return 0.0;
  }
  const std::size_t i = piece_at(std::clamp(s_m, 0.0, length_m()));
  const core::Vec2 d = points_[i + 1] - points_[i];
  return std::atan2(d.y(), d.x());
}

double Itinerary::curvature(double s_m) const
{
  if (points_.size() < 3) {
    return 0.0;
  }
  s_m = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = piece_at(s_m);
  const double t = (s_m - s_[i]) / (s_[i + 1] - s_[i]);
  return (1.0 - t) * vertex_kappa_[i] + t * vertex_kappa_[i + 1];
}

double Itinerary::lane_width_m(double s_m) const
{
  if (width_.empty()) {
    return 0.0;
  }
  return width_[piece_at(std::clamp(s_m, 0.0, length_m()))];
}

double Itinerary::project(const core::Vec2 & p) const
{
  if (points_.size() < 2) {
    return 0.0;
  }
  double best_d2 = std::numeric_limits<double>::infinity();
  double best_s = 0.0;
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const core::Vec2 d = points_[i + 1] - points_[i];
    const double len2 = d.squaredNorm();
    const double t = std::clamp((p - points_[i]).dot(d) / len2, 0.0, 1.0);
    const double d2 = (points_[i] + t * d - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_s = s_[i] + t * (s_[i + 1] - s_[i]);
    }
  }
  return best_s;
}

double Itinerary::project(const core::Vec2 & p, double s_lo_m, double s_hi_m) const
{
  if (points_.size() < 2) {
    return 0.0;
  }
  s_lo_m = std::clamp(s_lo_m, 0.0, length_m());
  s_hi_m = std::clamp(std::max(s_hi_m, s_lo_m), 0.0, length_m());
  double best_d2 = std::numeric_limits<double>::infinity();
  double best_s = s_lo_m;
  for (std::size_t i = piece_at(s_lo_m); i + 1 < points_.size() && s_[i] <= s_hi_m; ++i) {
    const core::Vec2 d = points_[i + 1] - points_[i];
    const double t = std::clamp((p - points_[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double s = std::clamp(s_[i] + t * (s_[i + 1] - s_[i]), s_lo_m, s_hi_m);
    const double d2 = (position(s) - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_s = s;
    }
  }
  return best_s;
}

double Itinerary::distance_to_next_crossroad_m(double s_m) const
{
  for (const CrossroadPass & c : crossroads_) {
    if (s_m < c.entry_s_m) {
      return c.entry_s_m - s_m;
    }
    if (s_m <= c.exit_s_m) {
      return 0.0;
    }
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace coopnav::map
