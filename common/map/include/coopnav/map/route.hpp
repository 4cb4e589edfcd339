#ifndef COOPNAV__MAP__ROUTE_HPP_
#define COOPNAV__MAP__ROUTE_HPP_

#include <cstdint>
#include <vector>

namespace coopnav::map
{

/// A route on the Topological Graph: the crossroads visited and the lanes (TG edges) driven.
///
/// Defined in `map` (not `routing`) so that Itinerary can be built from it without a
/// dependency cycle; `coopnav::routing::Route` is an alias of this type.
/// Invariant: `nodes.size() == edges.size() + 1`, `edges[i]` goes from `nodes[i]` to
/// `nodes[i + 1]`. A route from a node to itself has one node and no edge.
struct Route
{
  std::vector<std::uint32_t> nodes;  ///< TG node ids, start first
  std::vector<std::uint32_t> edges;  ///< TG edge ids, in travel order
  double cost_m{0.0};                ///< sum of TgEdge::length_m [m]
};

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__ROUTE_HPP_
