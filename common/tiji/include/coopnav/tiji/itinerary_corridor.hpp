#ifndef COOPNAV__TIJI__ITINERARY_CORRIDOR_HPP_
#define COOPNAV__TIJI__ITINERARY_CORRIDOR_HPP_

#include <limits>

#include "coopnav/map/driven_line.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/tiji/corridor.hpp"

namespace coopnav::tiji
{

/// How a map itinerary is turned into a drivable corridor: its centreline is the line the
/// car drives (map::driven_line, rounded as map::RoundingOptions says), its width the lanes'.
struct CorridorOptions : map::RoundingOptions
{
  double crossroad_extra_width_m{2.0};  ///< a junction is wider than a lane [m], over the pass
                                        ///< and crossroad_apron_m before and after it (kerb
                                        ///< radius), tapering to the lane width over as much again
};

/// \brief The corridor a car drives along a map itinerary (Pi_A of §5.2.3) between two arc
/// lengths of the itinerary.
///
/// The centreline is map::driven_line of the itinerary's polygon over the stretch.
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
