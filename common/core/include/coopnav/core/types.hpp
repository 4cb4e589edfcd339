#ifndef COOPNAV__CORE__TYPES_HPP_
#define COOPNAV__CORE__TYPES_HPP_

#include <cstdint>

#include <Eigen/Core>

namespace coopnav::core
{

/// Planar point or vector in the map's local metric frame [m] (x east, y north).
using Vec2 = Eigen::Vector2d;

/// Vehicle identifier, unique in a fleet. Small integer so it serialises as a short DDS key.
using VehicleId = std::uint32_t;
/// Crossroad (TG node) identifier.
using CrossroadId = std::uint32_t;

/// Planar pose: position [m] and heading [rad], counter-clockwise from +x.
struct Pose2
{
  Vec2 position{Vec2::Zero()};
  double heading_rad{0.0};
};

}  // namespace coopnav::core

#endif  // COOPNAV__CORE__TYPES_HPP_
