#ifndef COOPNAV__MAP__STREET_NETWORK_HPP_
#define COOPNAV__MAP__STREET_NETWORK_HPP_

#include <cstdint>
#include <string>
#include <vector>

#include "coopnav/core/types.hpp"

namespace coopnav::map
{

/// A future TG node: where streets meet or end.
struct StreetNode
{
  core::Vec2 position{core::Vec2::Zero()};  ///< [m]
  std::int64_t osm_id{0};
};

/// A street between two StreetNodes, with its lane layout (right-hand traffic).
struct StreetSpec
{
  std::uint32_t from{0};
  std::uint32_t to{0};
  /// Centreline from `from`'s position to `to`'s position, >= 2 points [m].
  std::vector<core::Vec2> centreline;
  int forward_lanes{1};   ///< lanes driven from -> to
  int backward_lanes{1};  ///< lanes driven to -> from
  double lane_width_m{3.5};
  std::string highway{"residential"};
  std::int64_t osm_way_id{0};
};

/// The street-level input of the graph builder: what the OSM reader and the grid generator
/// produce, and what a test can write by hand.
struct StreetNetwork
{
  std::vector<StreetNode> nodes;
  std::vector<StreetSpec> streets;
};

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__STREET_NETWORK_HPP_
