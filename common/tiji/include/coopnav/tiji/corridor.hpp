#ifndef COOPNAV__TIJI__CORRIDOR_HPP_
#define COOPNAV__TIJI__CORRIDOR_HPP_

#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/kinematics/footprint.hpp"

namespace coopnav::tiji
{

/// \brief A lane corridor: a centreline polyline with a lane width (the itinerary Pi_A of §5.2.3).
///
/// Tiji's own view of an itinerary, so that it does not depend on the map library; a map
/// Itinerary converts with `Corridor(itinerary.points(), widths sampled by lane_width_m(s))`.
/// Arc length s runs from 0 at the first point. The drivable area is the set of points whose
/// distance to the centreline is at most lane_width(s) / 2; beyond the two ends the first and
/// last segments are extended as straight lines. Immutable after construction: thread-safe.
class Corridor
{
public:
  /// Signed position of a point relative to the centreline.
  struct Projection
  {
    double s_m{0.0};        ///< arc length of the closest centreline point [m]
    double lateral_m{0.0};  ///< signed distance, positive to the left of travel [m]
  };

  /// \pre at least two points, consecutive points distinct; lane_width_m > 0.
  Corridor(std::vector<core::Vec2> centreline, double lane_width_m);
  /// One width per point (linearly interpolated along s). \pre widths.size() == centreline.size().
  Corridor(std::vector<core::Vec2> centreline, std::vector<double> lane_widths_m);

  double length_m() const { return cumulative_.back(); }
  const std::vector<core::Vec2> & points() const { return points_; }

  /// Centreline point at arc length s (clamped to [0, length]).
  core::Vec2 position(double s_m) const;
  /// Heading at s, interpolated linearly between segment midpoints (smooth on sampled arcs).
  double heading_rad(double s_m) const;
  /// Curvature at s: derivative of heading_rad(s) [1/m].
  double curvature_1pm(double s_m) const;
  /// Largest |curvature| over [s_from, s_to] [1/m].
  double max_abs_curvature_1pm(double s_from_m, double s_to_m) const;
  double lane_width_m(double s_m) const;

  /// Closest centreline point over the whole corridor.
  Projection project(const core::Vec2 & p) const;
  /// Closest centreline point among the segments overlapping [s_lo, s_hi] (faster).
  Projection project(const core::Vec2 & p, double s_lo_m, double s_hi_m) const;

  /// True if every sampled point of the footprint (corners and points along the long sides)
  /// lies within lane_width / 2 - margin of the centreline. `s_hint_m` is the rear axle's
  /// arc length; only segments within a car length (plus width + 1 m) of it are searched.
  bool contains_footprint(const kinematics::Footprint & footprint, double x_m, double y_m,
                          double theta_rad, double s_hint_m, double margin_m) const;

private:
  std::size_t segment_at(double s_m) const;

  std::vector<core::Vec2> points_;
  std::vector<double> widths_;
  std::vector<double> cumulative_;      // arc length at each point
  std::vector<double> seg_heading_;     // heading of each segment, unwrapped along the polyline
};

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__CORRIDOR_HPP_
