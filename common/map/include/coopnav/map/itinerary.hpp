#ifndef COOPNAV__MAP__ITINERARY_HPP_
#define COOPNAV__MAP__ITINERARY_HPP_

#include <cstdint>
#include <limits>
#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/map/route.hpp"

namespace coopnav::map
{

/// Itinerary Pi_A (thesis §5.2, Fig. 5.4): the route's raw polygonal path in the GG, with
/// arc length s [m] from its start. Piecewise linear: heading is constant on each piece,
/// curvature is the discrete turning rate at the vertices spread linearly over the pieces.
/// Immutable after construction; cheap queries are O(log n), project() is O(n).
class Itinerary
{
public:
  /// A crossroad the itinerary drives through (not its start or goal node).
  ///
  /// entry/exit are the connector's geometry (conflict regions, Tiji corridors); stop/clear
  /// are where a car must stand without a slot and where it has left the crossroad, from
  /// CityMap::crossroad_limits (see compute_crossroad_limits):
  /// stop_s_m <= entry_s_m <= exit_s_m <= clear_s_m.
  struct CrossroadPass
  {
    std::uint32_t node{kInvalidId};     ///< TG node
    double s_m{0.0};                    ///< middle of the turn
    double entry_s_m{0.0};              ///< end of the in-lane: the connector starts here
    double exit_s_m{0.0};               ///< start of the out-lane: the connector ends here
    std::uint32_t in_edge{kInvalidId};  ///< TG edge arriving
    std::uint32_t out_edge{kInvalidId};  ///< TG edge leaving
    /// Geometric stop line: a car without a slot keeps its front bumper at or before it; a car
    /// standing there (or further back) keeps the clearance from every turn of the crossroad
    /// that starts on another in-lane [m of arc length]. from_polyline: entry_s_m if left NaN.
    double stop_s_m{std::numeric_limits<double>::quiet_NaN()};
    /// Clearing point: once the rear bumper is past it, the car keeps the clearance from every
    /// path of the crossroad that leaves on another out-lane, including cars standing at their
    /// stop lines [m]. from_polyline: exit_s_m if left NaN.
    double clear_s_m{std::numeric_limits<double>::quiet_NaN()};
    /// The stop line or the clearing point hit the cap (StopLineParams::max_setback_m or the
    /// lane's length; LaneCrossroadLimits::stop_capped / clear_capped): it keeps clear of the
    /// turns only, NOT of every other path (the lanes themselves overlap, or are too short).
    bool limits_capped{false};
  };

  /// A lane (TG edge) the itinerary drives along.
  struct LaneStretch
  {
    std::uint32_t tg_edge{kInvalidId};
    std::uint32_t street{kInvalidId};
    bool forward{true};  ///< along the street's digitised direction
    double begin_s_m{0.0};
    double end_s_m{0.0};
  };

  Itinerary() = default;
  /// The GG polyline of `route` on `city`: lane pieces, and a straight connector at every
  /// intermediate crossroad. \pre route is valid on city.tg() (ids, continuity).
  Itinerary(const CityMap & city, const Route & route);

  /// Hand-built itinerary (tests, synthetic scenarios): consecutive duplicate points are
  /// dropped; `crossroads` and `lanes` are taken as given (s values on this polyline).
  static Itinerary from_polyline(std::vector<core::Vec2> points, double lane_width_m,
                                 std::vector<CrossroadPass> crossroads = {},
                                 std::vector<LaneStretch> lanes = {});

  double length_m() const { return s_.empty() ? 0.0 : s_.back(); }
  /// Point at arc length s (clamped to [0, length]) [m].
  core::Vec2 position(double s_m) const;
  /// Direction of travel at s [rad]; at a vertex, the piece that starts there.
  double heading_rad(double s_m) const;
  /// Signed curvature at s [1/m], > 0 turning left.
  double curvature(double s_m) const;
  double lane_width_m(double s_m) const;
  /// Arc length of the point of the itinerary closest to p [m].
  double project(const core::Vec2 & p) const;
  /// Same, among the pieces overlapping [s_lo_m, s_hi_m] only: O(log n + pieces searched).
  /// For a moving vehicle that knows roughly where it is (an itinerary can pass the same
  /// place twice, out and back along one street). The result lies in [s_lo, s_hi] clamped
  /// to [0, length].
  double project(const core::Vec2 & p, double s_lo_m, double s_hi_m) const;
  /// Distance from s to the entry of the next crossroad pass (0 inside a crossroad,
  /// +infinity when no crossroad is ahead; the goal node is not a pass) [m].
  double distance_to_next_crossroad_m(double s_m) const;

  const std::vector<CrossroadPass> & crossroads() const { return crossroads_; }
  const std::vector<LaneStretch> & lanes() const { return lanes_; }
  const std::vector<core::Vec2> & points() const { return points_; }
  /// Arc length of each point [m].
  const std::vector<double> & arc_lengths() const { return s_; }
  const Route & route() const { return route_; }

private:
  void finish();
  std::size_t piece_at(double s_m) const;

  std::vector<core::Vec2> points_;
  std::vector<double> s_;             // arc length of each point
  std::vector<double> width_;         // per piece
  std::vector<double> vertex_kappa_;  // per point
  std::vector<CrossroadPass> crossroads_;
  std::vector<LaneStretch> lanes_;
  Route route_;
};

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__ITINERARY_HPP_
