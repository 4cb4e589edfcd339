#ifndef COOPNAV__TIJI__CORRIDOR_BUILDER_HPP_
#define COOPNAV__TIJI__CORRIDOR_BUILDER_HPP_

#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/tiji/corridor.hpp"

namespace coopnav::tiji
{

/// A stretch of constant curvature (0 = straight; positive turns left).
struct Stretch
{
  double length_m{0.0};
  double curvature_1pm{0.0};
};

/// \brief Builds a corridor by chaining stretches from `start`, sampling the centreline every
/// `step_m`. For hand-built test and benchmark roads (straights, turns, S-curves) when no map
/// is at hand.
Corridor build_corridor(const core::Pose2 & start, const std::vector<Stretch> & stretches,
                        double lane_width_m, double step_m = 1.0);

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__CORRIDOR_BUILDER_HPP_
