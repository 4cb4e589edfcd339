#ifndef COOPNAV__ROUTING__ROUTING_HPP_
#define COOPNAV__ROUTING__ROUTING_HPP_

#include <cstdint>
#include <optional>
#include <vector>

#include "coopnav/map/route.hpp"
#include "coopnav/map/topological_graph.hpp"

namespace coopnav::routing
{

/// The route type lives in coopnav::map (so Itinerary can take it); this is the same type.
using Route = map::Route;

/// TG elements that cannot be used (a blocked street lane or crossroad, thesis §5.2).
/// Empty vectors mean nothing is blocked. An edge is usable if neither it nor its end nodes
/// are blocked.
struct Blockage
{
  std::vector<char> edge_blocked;  ///< indexed by TG edge id
  std::vector<char> node_blocked;  ///< indexed by TG node id

  bool edge(std::uint32_t e) const { return e < edge_blocked.size() && edge_blocked[e]; }
  bool node(std::uint32_t n) const { return n < node_blocked.size() && node_blocked[n]; }
  bool usable(const map::TopologicalGraph & tg, std::uint32_t e) const;
};

/// Counters of one search.
struct SearchStats
{
  std::size_t expansions{0};  ///< nodes taken from the open list and expanded
};

/// A* on the TG with cost = TgEdge::length_m and the straight-line distance to the goal as
/// heuristic (admissible and consistent: length_m is never below the chord).
/// \return the shortest route, or std::nullopt if the goal is unreachable, an id is out of
///   range, or the start or goal node is blocked. Deterministic (ties: lower node id).
/// Allocates O(nodes); thread-safe for a shared const graph.
std::optional<Route> astar(const map::TopologicalGraph & tg, std::uint32_t from, std::uint32_t to,
                           const Blockage * blocked = nullptr, SearchStats * stats = nullptr);

/// Dijkstra, the reference for A* (same contract, no heuristic).
std::optional<Route> dijkstra(const map::TopologicalGraph & tg, std::uint32_t from,
                              std::uint32_t to, const Blockage * blocked = nullptr,
                              SearchStats * stats = nullptr);

}  // namespace coopnav::routing

#endif  // COOPNAV__ROUTING__ROUTING_HPP_
