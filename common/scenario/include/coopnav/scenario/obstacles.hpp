#ifndef COOPNAV__SCENARIO__OBSTACLES_HPP_
#define COOPNAV__SCENARIO__OBSTACLES_HPP_

#include <cstdint>
#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/map/city_map.hpp"

namespace coopnav::scenario
{

/// Where static obstacles go (keys obstacles.* of the configuration).
struct ObstacleParams
{
  int count{0};                     ///< obstacles placed, at most one per street
  std::uint64_t seed{1};
  double length_m{4.5};             ///< a parked car
  double width_m{1.8};
  /// Centre this far right of the lane centre line [m]: 1.2 m puts a 1.8 m wide car from
  /// 0.3 m right of the centre line to 0.3 m beyond the edge of a 3.5 m lane, so a car cannot
  /// pass inside its lane and must dodge into the opposite one.
  double lateral_offset_m{1.2};
  /// Clear road kept between an obstacle and the stop line / clearing point at either end
  /// of its lane [m]: a car that dodges is back in its lane before it has to stop for the
  /// crossroad, and one that spawns at the lane start has room to brake.
  double clear_of_crossroads_m{25.0};
};

/// One static obstacle: a box on a lane. The ground truth that the observer checks collisions
/// against and the vehicles' simulated range sensors see.
struct StaticObstacle
{
  std::uint32_t id{0};
  std::uint32_t tg_edge{map::kInvalidId};  ///< the lane it stands on
  double lane_s_m{0.0};                    ///< its centre's arc length along that lane
  core::Vec2 centre{core::Vec2::Zero()};
  double heading_rad{0.0};                 ///< the lane's heading there
  double length_m{0.0};
  double width_m{0.0};
};

/// Places params.count obstacles on lanes of two-way streets (the opposite lane is where a
/// car dodges), one per street, each clear_of_crossroads_m from both crossroad limits of its
/// lane. Deterministic for (map, params): every process computes the same list.
/// \throws ScenarioError (naming obstacles.count) when fewer streets can hold one.
std::vector<StaticObstacle> place_obstacles(const map::CityMap & city, const ObstacleParams & params);

}  // namespace coopnav::scenario

#endif  // COOPNAV__SCENARIO__OBSTACLES_HPP_
