#ifndef COOPNAV__TIJI__LANE_EXITS_HPP_
#define COOPNAV__TIJI__LANE_EXITS_HPP_

#include <vector>

#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/tiji/corridor.hpp"

namespace coopnav::tiji
{

/// Itinerary arc length of the corridor point every `step_m` of corridor arc length (the
/// last entry is the corridor's end): the itinerary point nearest each one, searched forward
/// from the previous match, so the result is non-decreasing. A corridor stays within a few
/// metres of the itinerary it was built from, except on U-turn loops, whose points map near
/// their corner.
std::vector<double> itinerary_s_along(const Corridor & corridor, const map::Itinerary & itinerary,
                                      double step_m);

/// A stretch of a corridor over which a car following its centreline has part of its body
/// outside its own lane (the itinerary's polyline widened to its lane width): a bend sharper
/// than the car can take inside its lane, or a turn loop, whose arcs reach into the lane
/// beside (on a two-way street, the oncoming one). Crossroad turns leave the lane too, by
/// design: their connector is a straight line.
struct LaneExit
{
  double cs_begin_m{0.0};  ///< corridor arc length of the rear axle where the body first leaves
  double cs_end_m{0.0};    ///< ... and where it is back inside (the last sample outside)
  double depth_m{0.0};     ///< farthest any body corner gets beyond the lane's edge [m]
};

/// The stretches where `body`, its rear axle on the corridor's centreline with the corridor's
/// heading, sampled every `step_m` (itinerary_s[j] at corridor arc length j * step_m, from
/// itinerary_s_along), has a corner beyond the edge of its lane by more than a car of its
/// width centred in the lane beside keeps from that edge, (lane width - body width) / 2, less
/// `tracking_allowance_m` for how far either car strays from its nominal path (never less
/// than 0; the lane beside is taken as wide as ours). Samples outside at most 2 steps apart
/// belong to one stretch. In travel order.
std::vector<LaneExit> lane_exits(const Corridor & corridor, const map::Itinerary & itinerary,
                                 const std::vector<double> & itinerary_s, double step_m,
                                 const kinematics::Footprint & body, double tracking_allowance_m);

/// `body` with its rear axle on the corridor's centreline and the corridor's heading, every
/// `step_m` from 1 m before `exit` to 0.5 m past it (within the corridor): the sweep of a car
/// that drives the stretch.
std::vector<kinematics::PlacedFootprint> bodies_along(const Corridor & corridor, const LaneExit & exit,
                                                      const kinematics::Footprint & body, double step_m);

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__LANE_EXITS_HPP_
