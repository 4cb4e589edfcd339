#ifndef COOPNAV__SCENARIO__OBSTACLES_HPP_
#define COOPNAV__SCENARIO__OBSTACLES_HPP_

#include <cstdint>
#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/scenario/scenario.hpp"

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
  /// A parked car stands where its lane runs straight: the lane's heading turns by at most
  /// max_bend_rad from straight_before_m before its centre to straight_after_m past it (the
  /// approach to the standoff, and the escape's way past it and its goal stretch). An escape
  /// out of the opposite lane into a sharp bend just past the car is rarely found in the
  /// planner's budget: one Krems car tried 159 times (docs/ARCHITECTURE.md).
  double straight_before_m{12.0};
  double straight_after_m{18.0};
  double max_bend_rad{0.35};
  /// Lanes closed at their mouth (road works): a barrier across the whole lane just past the
  /// clearing point of the crossroad it leaves. No car gets past it; one whose route enters
  /// that lane must see it before it commits to the crossroad and take another way (D* Lite).
  int closures{0};
  double closure_inset_m{2.0};      ///< barrier this far past the lane's clearing point [m]
  double closure_depth_m{1.0};      ///< its extent along the lane [m]
  /// A lane is closed only where every car coming to its crossroad sees the barrier from the
  /// point where it must decide whether to enter (its braking distance before the stop line):
  /// the straight line from each stop line of that crossroad to the barrier is at most this
  /// long [m]. runtime::load_fleet derives it from the sensor range and the braking distance.
  double closure_sight_m{0.0};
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
  bool closure{false};                     ///< a barrier across the lane (else a parked car)
};

/// Places params.count parked cars on lanes of two-way streets (the opposite lane is where a
/// car dodges), one per street, each clear_of_crossroads_m from both crossroad limits of its
/// lane; then params.closures barriers, each on a street of its own, on lanes that no trip
/// starts or ends on (`trips`: a car cannot spawn in a barrier, and a goal behind one is no
/// goal), whose crossroad is a real one, that closure_sight_m allows, and whose closing
/// leaves a way around it (every closed lane's end is still reachable from its start).
/// Deterministic for (map, params, trips): every process computes the same list.
/// \throws ScenarioError (naming obstacles.count or obstacles.closures) when the map cannot
/// hold that many.
std::vector<StaticObstacle> place_obstacles(const map::CityMap & city, const ObstacleParams & params,
                                            const std::vector<Trip> & trips = {});

}  // namespace coopnav::scenario

#endif  // COOPNAV__SCENARIO__OBSTACLES_HPP_
