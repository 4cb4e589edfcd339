#ifndef COOPNAV__MAP__STOP_LINES_HPP_
#define COOPNAV__MAP__STOP_LINES_HPP_

#include <cstdint>
#include <vector>

#include "coopnav/map/driven_line.hpp"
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
  /// Two crossroads joined by a lane shorter than this are a cluster: the stop lines of their
  /// other lanes also keep clear of the lines driven through both (in-lane, short lane,
  /// out-lane, rounded over both corners as a trip's corridor is), with driven_lines; clearing
  /// points and the short lane's own limits are solved for each crossroad alone. The owners
  /// decide such a pass as one (scenario::kJointOwnershipLaneM, the same 10 m); chains of more
  /// than two are taken pair by pair [m]. 0: each crossroad alone, as until session 28.
  double cluster_lane_m{10.0};
  /// Also solve for the line cars drive (map::driven_line, rounded as driven_rounding says:
  /// the corridor of every vehicle, vehicle::vehicle_corridor), for the crossing bodies and
  /// for the standing one. A turn's arc cuts up to corner_offset_m inside its corner, and
  /// begins before the stop line: on the polygon alone a car standing at its stop line on
  /// Krems was touched by a car turning right in front of it (crossroad 16, session 26).
  /// Not for U-turns: their loops would push the other stop lines back by metres, and fleet
  /// trips do not turn round at crossroads (scenario::draw_trips; 0 of 1785 passes of a
  /// Krems sweep did). Off: the polygon only, as until session 26.
  bool driven_lines{true};
  /// The arc at a corner within an apron of a crossroad passes at most this far inside the
  /// corner point (RoundingOptions::max_corner_offset_m) [m]: a 90-degree crossroad turn gets
  /// a 6 m radius, close to the lanes rather than across the block; a gentle bend keeps a wide
  /// arc (up to 25 m); a sharper turn no less than the car's turning radius (x
  /// u_turn_radius_factor: RoundingOptions::min_corner_radius_m).
  double corner_offset_m{2.5};
  /// The same bound for bends away from crossroads (RoundingOptions::street_corner_offset_m)
  /// [m]: half the 0.85 m between a 1.8 m car and a 3.5 m lane's edge, rounded up, so that a
  /// bend of a two-way street keeps the car in its lane. 2.5 m there put a car's centre 1.6 m
  /// from an oncoming car's on Krems. A bend sharper than the car can turn within that still
  /// gets the car's turning radius (x u_turn_radius_factor).
  double street_corner_offset_m{0.5};
  /// U-turns become loops this much wider than the car's smallest turning circle
  /// (wheelbase / tan(max_steer)), so that a plan from a slightly-off state can still follow them.
  double u_turn_radius_factor{1.15};
};

/// How the cars of these parameters round the corners of their itineraries: the one
/// RoundingOptions of every vehicle's corridor and of the stop lines' driven lines.
RoundingOptions driven_rounding(const StopLineParams & params);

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
  /// Where `to` is a dead end that cars turn round in: a car whose front bumper stands this far
  /// or further before the lane end keeps clear of the loop of a car turning round there (its
  /// arcs off the lane and its way out on the lane back), in [0, cap]. 0 elsewhere. A car does
  /// not follow one that turns round (neither is the other's leader once the loop swings off the
  /// lane): a trip that ends in the dead end ends here (scenario::goal_setback_m; Krems 374,
  /// N = 100 seed 6: a car whose trip ended at the stub's end drove into one turning round).
  /// The cap is twice StopLineParams::max_setback_m, or the lane's length. Krems: 99 dead-end
  /// lanes, median 14.5 m (the loop starts its first swing 12 m before the lane end).
  double turn_round_setback_m{0.0};
  bool turn_round_capped{false};  ///< the loop's sweep reaches further back than the cap
  /// Where `to` is a dead end that cars turn round in: how far along the lane back out (from its
  /// start) the U-turn's driven line is on that lane again for a car length [m]. A car whose
  /// rear bumper is past it stands on the way out; one further in stands across its loop, where
  /// cars come into the dead end (scenario::has_short_dead_end_turn). The lane's length where the
  /// line never gets back on it; 0 elsewhere. Krems: median 12.4 m, p90 23.4 m (99 dead-end lanes).
  double turn_round_rejoin_m{0.0};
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
///   without end. A driven line's arc off its lane alongside keeps 0.1 m (cars track their
///   corridors to centimetres, and such an arc had passed 1-2 cm from a standing car).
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
/// Dead ends get zero stop lines and clearing points; their in-lanes get the turn-round setback
/// (the same test against the sweep of the U-turn's driven line, from where it leaves the
/// in-lane). Deterministic. Krems (335 crossroads, 841 stop lines): ~20 ms for each crossroad
/// alone; the lines through clusters, and solving the crossroad of a cluster again once the
/// other's limits moved (which moves nothing on Krems), make the whole city load ~0.2-0.3 s
/// instead of 116 ms, in every process (docs/PERFORMANCE.md).
/// \pre gg and tg come from one build_city (connectors run from lane ends to lane starts).
/// \return one entry per TG edge, indexed by edge id.
std::vector<LaneCrossroadLimits> compute_crossroad_limits(const GeometricGraph & gg,
                                                          const TopologicalGraph & tg,
                                                          const StopLineParams & params);

/// True where the turn from lane `in` onto lane `out` (at the crossroad between them) is sharper
/// than 120 degrees, measured over the last (first) RoundingOptions::min_piece_m of each lane,
/// which the corridor merges into one corner: the car drives it as a forward-only loop
/// (RoundingOptions::u_turn_radius_m). Trips avoid such turns (scenario::has_turn_loop), and
/// the driven lines of the stop lines leave them out, as they do U-turns.
bool turns_in_a_loop(const GeometricGraph & gg, const TopologicalGraph & tg, std::uint32_t in,
                     std::uint32_t out);

/// Lane `in` then lane `out` is neither a U-turn nor a turn loop: the turns trips are drawn
/// through and the driven lines of the stop lines are solved for.
bool is_regular_turn(const GeometricGraph & gg, const TopologicalGraph & tg, std::uint32_t in,
                     std::uint32_t out);

/// Off-tracking allowance around a connector of length `chord_m` turning by `turn_rad` (see
/// compute_crossroad_limits; applied only with StopLineParams::off_tracking) [m].
double turn_allowance_m(const StopLineParams & params, double chord_m, double turn_rad);

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__STOP_LINES_HPP_
