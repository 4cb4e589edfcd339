#ifndef COOPNAV__MAP__STOP_LINES_HPP_
#define COOPNAV__MAP__STOP_LINES_HPP_

#include <cstdint>
#include <vector>

#include "coopnav/map/geometric_graph.hpp"
#include "coopnav/map/topological_graph.hpp"

namespace coopnav::map
{

/// \brief Car geometry and margins behind the geometric stop lines and clearing points.
///
/// The defaults are the fleet's car (vehicle.length_m, width_m, wheelbase_m, phi_max_rad of
/// deploy/config/default.yaml); every car of a fleet must fit in this box for the stop lines to
/// hold. Plain data.
struct StopLineParams
{
  double car_length_m{4.0};     ///< bumper to bumper [m]
  double car_width_m{1.8};      ///< [m]
  double wheelbase_m{2.5};      ///< for the turn allowance [m]
  double max_steer_rad{0.55};   ///< steering bound: tightest rear-axle radius wheelbase / tan [rad]
  double clearance_m{0.5};      ///< kept between a standing car and another path's sweep [m]
  /// Stop lines are never set back further than this from the lane end, nor clearing points
  /// further than this from the lane start (nor further than the lane's own length); a lane
  /// that would need more is flagged and solved against the turns alone
  /// (LaneCrossroadLimits::stop_capped, clear_capped) [m].
  double max_setback_m{15.0};
  /// Grow the sweep around turns by the car's off-tracking (see compute_crossroad_limits).
  /// Off: only the exact bodies of cars that follow the itinerary, as the simulation does.
  bool off_tracking{true};
  /// U-turns are paths the TG allows (every in-lane/out-lane pair is a connector).
  bool include_u_turns{true};
};

/// \brief Where a car stands and where it has cleared a crossroad, per lane (TG edge).
///
/// A lane ends at one crossroad (its `to`) and starts at one (its `from`), so one entry per TG
/// edge holds both the stop line of (to, edge) and the clearing point of (from, edge).
struct LaneCrossroadLimits
{
  /// A car waiting for a slot at `to` keeps its front bumper at least this far before the lane
  /// end (the connector's start, Itinerary::CrossroadPass::entry_s_m) [m], in [0, cap].
  double stop_setback_m{0.0};
  /// Rear bumper of a car leaving `from` on this lane is clear of every other path once it is
  /// this far past the lane start (the connector's end, CrossroadPass::exit_s_m) [m], in
  /// [0, cap].
  double clear_advance_m{0.0};
  /// The stop line would have needed more than the cap: the lanes themselves overlap near the
  /// crossroad (carriageways meeting at a few degrees), or the lane is shorter than the
  /// setback. stop_setback_m then clears the turns (connector sweeps) only, as far as the cap
  /// allows: a car standing there is NOT clear of every other path.
  bool stop_capped{false};
  bool clear_capped{false};  ///< the same for the clearing point
};

/// \brief Geometric stop lines and clearing points of every crossroad of a city.
///
/// A path through crossroad v is the itinerary geometry of one (in-lane, out-lane) pair: the
/// in-lane polyline, the straight connector, the out-lane polyline, on which a car's body is the
/// rectangle (length x width) centred on the path with the heading of the piece it is on (as
/// map::Itinerary places it, as vehicles report their state and as the collision monitor tests
/// it). At a vertex the heading jumps, so the body of a turning car swings up to half its
/// diagonal (2.19 m for 4 x 1.8 m) off the path, much more than half its width. The path's
/// swept area is the union of those rectangles from the car's front at the path's stop line to
/// its rear at the path's clearing point, exactly: one convex hull per straight piece. With
/// `off_tracking`, the sweep of the connector is grown by the off-tracking of a real car on
/// that turn, sqrt(R^2 + wheelbase^2) - R, with R the radius of the arc tangent to both lanes
/// through the connector's ends (chord / (2 sin(turn / 2))) but at least the car's tightest
/// radius wheelbase / tan(max_steer): 0 for a straight connector, 0.70 m for the default car's
/// tightest turn.
///
/// - Stop line of in-lane i: the smallest setback such that a car whose front bumper stands
///   there or anywhere further back (up to the cap) keeps `clearance_m` (+ the off-tracking)
///   from the sweep of every path of v that starts on another in-lane. Lane pieces running
///   (anti)parallel to the standing car (within 10 deg) only need to not overlap it: their
///   spacing is the lane layout's (>= one lane width, >= 2.25 m from the importer), not the
///   crossroad's, and the clearance there would push stop lines of narrow two-way streets back
///   without end.
/// - Clearing point of out-lane o: the smallest advance such that a car whose rear bumper is
///   there or further on keeps the same margins from every path of v that leaves on another
///   out-lane (also from cars standing at their stop lines: the sweeps start there).
/// - Each crossroad is solved as a fixed point (sweeps reach from the other stop lines to the
///   other clearing points, which only grow; one or two rounds in practice). Where lanes
///   overlap, a stop line and a clearing point push each other outwards: the first to reach
///   the cap is flagged and solved against the turns (connector sweeps) alone, and the
///   crossroad is solved again.
/// The exact test per (piece of the standing car's lane, piece of a sweep) is a segment
/// clipped against the Minkowski difference of the sweep and the body, grown by the margin.
///
/// Dead ends get zeros. Deterministic. Krems (335 crossroads, 841 stop lines): ~20 ms.
/// \pre gg and tg come from one build_city (connectors run from lane ends to lane starts).
/// \return one entry per TG edge, indexed by edge id.
std::vector<LaneCrossroadLimits> compute_crossroad_limits(const GeometricGraph & gg,
                                                          const TopologicalGraph & tg,
                                                          const StopLineParams & params);

/// Off-tracking allowance around a connector of length `chord_m` turning by `turn_rad` (see
/// compute_crossroad_limits; applied only with StopLineParams::off_tracking) [m].
double turn_allowance_m(const StopLineParams & params, double chord_m, double turn_rad);

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__STOP_LINES_HPP_
