#ifndef COOPNAV__TIJI__ITINERARY_CORRIDOR_HPP_
#define COOPNAV__TIJI__ITINERARY_CORRIDOR_HPP_

#include <limits>

#include "coopnav/map/itinerary.hpp"
#include "coopnav/tiji/corridor.hpp"

namespace coopnav::tiji
{

/// How a map itinerary is turned into a drivable corridor.
struct CorridorOptions
{
  double step_m{0.5};                   ///< sampling of straights and arcs [m]
  double simplify_tolerance_m{0.3};     ///< Douglas-Peucker tolerance on the raw polygon [m]
  double min_piece_m{8.0};              ///< shorter pieces are merged into their corner [m]
  double max_fillet_radius_m{25.0};     ///< largest arc put at a corner [m]
  /// The arc at a corner passes at most this far inside the corner point [m]: a sharp corner
  /// (a crossroad turn) gets a tight arc close to the lanes, a gentle bend a wide one.
  /// Infinite = only max_fillet_radius_m and the piece lengths limit the radius.
  double max_corner_offset_m{std::numeric_limits<double>::infinity()};
  /// The same bound for corners away from crossroads (farther than crossroad_apron_m from a
  /// pass) [m]. On a two-way street a bend's arc cut 2.5 m inside the corner puts the car's
  /// centre across the centre line, into the oncoming lane; about half the margin between car
  /// and lane keeps it in its own. Never tighter than min_corner_radius_m allows.
  double street_corner_offset_m{std::numeric_limits<double>::infinity()};
  /// Smallest arc the street bound may force [m] (the car's turning radius): a bend sharper
  /// than the car can turn within its lane still gets an arc it can drive.
  double min_corner_radius_m{0.0};
  double crossroad_extra_width_m{2.0};  ///< a junction is wider than a lane [m]
  double crossroad_apron_m{8.0};        ///< ... also this far before and after it (kerb radius),
                                        ///< then tapering to the lane width over as much again [m]
  /// Turn-around loop for U-turns [m]: a corner that turns by more than 120 degrees and whose
  /// largest fillet would be tighter than this becomes a forward-only loop of this radius
  /// (away, around, away: a "light bulb" centred on the corner), which a car whose smallest
  /// turning radius is below it can drive. It starts sqrt(3) times its radius before the
  /// corner, or, where half a piece is shorter than that, it is moved past the corner (beyond
  /// a dead end) so that it starts within half of each piece. 0 = off: such corners stay
  /// cusps (no car can follow them without reversing).
  double u_turn_radius_m{0.0};
};

/// \brief The corridor a car drives along a map itinerary (Pi_A of §5.2.3) between two arc
/// lengths of the itinerary.
///
/// The itinerary is the GG's raw polygon: lanes are OSM polylines with pieces down to a few
/// centimetres, and every crossroad is a straight connector of 2-7 m, so its heading jumps at
/// vertices and a 90-degree turn is two 45-degree corners 3 m apart, which no car can follow
/// inside a 3 m lane. The centreline is therefore (1) simplified (Douglas-Peucker), (2) pinned
/// to the lane centre where each crossroad's apron and taper end (2 crossroad_apron_m past the
/// pass, where that is on a street), (3) rid of pieces shorter than min_piece_m by replacing
/// their two corners with the one where the neighbouring pieces meet (or by the middle of the
/// piece for an S-jog; pinned vertices stay), and (4) rounded with
/// a circular fillet at each remaining corner, as large as max_fillet_radius_m allows with each
/// fillet using at most half of each adjacent piece, so consecutive fillets never overlap.
/// Widths come from the itinerary at the closest point, plus crossroad_extra_width_m inside a
/// crossroad pass and crossroad_apron_m around it, where the car turns within the junction and
/// its rounded kerbs rather than within its lane (a turn's fillet starts up to its radius
/// before the corner).
/// The corridor's arc length starts at 0 at `s_from_m` and differs slightly from the
/// itinerary's: map between the two by projection.
/// \throws std::invalid_argument unless s_from_m < s_to_m on an itinerary of >= 2 points.
Corridor corridor_from_itinerary(const map::Itinerary & itinerary, double s_from_m = 0.0,
                                 double s_to_m = std::numeric_limits<double>::infinity(),
                                 const CorridorOptions & options = {});

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__ITINERARY_CORRIDOR_HPP_
