#ifndef COOPNAV__MAP__DRIVEN_LINE_HPP_
#define COOPNAV__MAP__DRIVEN_LINE_HPP_

#include <limits>
#include <vector>

#include "coopnav/core/types.hpp"

namespace coopnav::map
{

/// \brief How the line a car drives is rounded from an itinerary's polygon.
///
/// One place for the geometry that both the car's corridor (tiji::corridor_from_itinerary) and
/// the stop lines (compute_crossroad_limits) rest on: a stop line only holds if it is computed
/// for the line the cars really drive.
struct RoundingOptions
{
  double step_m{0.5};                ///< sampling of straights and arcs [m]
  double simplify_tolerance_m{0.3};  ///< Douglas-Peucker tolerance on the raw polygon [m]
  double min_piece_m{8.0};           ///< shorter pieces are merged into their corner [m]
  double max_fillet_radius_m{25.0};  ///< largest arc put at a corner [m]
  /// The arc at a corner passes at most this far inside the corner point [m]: a sharp corner
  /// (a crossroad turn) gets a tight arc close to the lanes, a gentle bend a wide one.
  /// Infinite = only max_fillet_radius_m and the piece lengths limit the radius.
  double max_corner_offset_m{std::numeric_limits<double>::infinity()};
  /// The same bound for corners away from crossroads (farther than crossroad_apron_m from a
  /// pass) [m]. On a two-way street a bend's arc cut 2.5 m inside the corner puts the car's
  /// centre across the centre line, into the oncoming lane; about half the margin between car
  /// and lane keeps it in its own. Never tighter than min_corner_radius_m allows.
  double street_corner_offset_m{std::numeric_limits<double>::infinity()};
  /// Smallest arc either offset bound may force [m] (the car's turning radius): a bend
  /// sharper than the car can turn within its lane, or a crossroad turn sharper than 90
  /// degrees, still gets an arc it can drive (where the pieces leave room for it). On Krems a
  /// 116-degree turn rounded to 2.8 m within the crossroad bound had the car swing 1.5 m wide
  /// of the line the stop lines are solved for.
  double min_corner_radius_m{0.0};
  double crossroad_apron_m{8.0};  ///< a junction's kerb radius: corners this close to a pass
                                  ///< are crossroad corners; anchors at twice this [m]
  /// Turn-around loop for U-turns [m]: a corner that turns by more than 120 degrees and whose
  /// largest fillet would be tighter than this becomes a forward-only loop of this radius
  /// (away, around, away: a "light bulb" centred on the corner), which a car whose smallest
  /// turning radius is below it can drive. It starts sqrt(3) times its radius before the
  /// corner, or, where half a piece is shorter than that, it is moved past the corner (beyond
  /// a dead end) so that it starts within half of each piece. 0 = off: such corners stay
  /// cusps (no car can follow them without reversing).
  double u_turn_radius_m{0.0};
};

/// A crossroad pass of a polygon: from its in-lane's end to its out-lane's start, in the
/// polygon's arc length [m].
struct PassSpan
{
  double entry_s_m;
  double exit_s_m;
};

/// \brief The line a car drives along a polygon (thesis §5.2.3, Pi_A).
///
/// `points` with arc lengths `s` (same size, increasing) is a piece of an itinerary's raw
/// polygon: lanes are OSM polylines with pieces down to a few centimetres, and every
/// crossroad is a straight connector of 2-7 m, so its heading jumps at vertices and a
/// 90-degree turn is two 45-degree corners 3 m apart, which no car can follow inside a 3 m
/// lane. The line is therefore (1) simplified (Douglas-Peucker), (2) pinned to the lane centre
/// where each crossroad's apron and taper end (2 crossroad_apron_m past the pass, where that is
/// on a street), (3) rid of pieces shorter than min_piece_m by replacing their two corners
/// with the one where the neighbouring pieces meet (or by the middle of the piece for an
/// S-jog; pinned vertices and the two ends stay), and (4) rounded with a circular fillet at
/// each remaining corner, as large as max_fillet_radius_m allows with each fillet using at
/// most half of each adjacent piece (so consecutive fillets never overlap), passing at most
/// max_corner_offset_m inside a corner within crossroad_apron_m of a pass and at most
/// street_corner_offset_m elsewhere, and never tighter than min_corner_radius_m. `passes` are every pass of the itinerary (those outside
/// [s.front(), s.back()] decide only where anchors may go). Sampled every step_m.
std::vector<core::Vec2> driven_line(const std::vector<core::Vec2> & points,
                                    const std::vector<double> & s,
                                    const std::vector<PassSpan> & passes,
                                    const RoundingOptions & options);

/// Where a point of a line lies on a polygon: its closest polygon point's arc length, and how
/// far off the polygon it is.
struct PolygonProjection
{
  double s_m;
  double off_m;
};

/// Each of `line` projected on the polygon (`points`, arc lengths `s`): the closest point,
/// searched forward from the previous point's match over the next 40 m of polygon (a polygon
/// may pass the same place twice, as a trip turning round does), starting at arc length
/// `s_from_m`.
std::vector<PolygonProjection> project_forward(const std::vector<core::Vec2> & line,
                                               const std::vector<core::Vec2> & points,
                                               const std::vector<double> & s, double s_from_m);

/// 1 over a pass and its aprons, tapering to 0 over the next apron length (how much of a
/// junction's width is there at arc length s).
double crossroad_weight(const std::vector<PassSpan> & passes, double s_m, double apron_m);

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__DRIVEN_LINE_HPP_
