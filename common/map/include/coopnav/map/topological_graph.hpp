#ifndef COOPNAV__MAP__TOPOLOGICAL_GRAPH_HPP_
#define COOPNAV__MAP__TOPOLOGICAL_GRAPH_HPP_

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "coopnav/core/types.hpp"

namespace coopnav::map
{

/// Marks "no such node / edge" in id fields.
inline constexpr std::uint32_t kInvalidId = std::numeric_limits<std::uint32_t>::max();

/// What a TG node stands for (thesis §5.1: a node per crossroad or dead end).
enum class NodeKind : std::uint8_t
{
  Crossroad = 0,  ///< two or more streets meet (degree-2 nodes only where the lane layout changes)
  DeadEnd = 1,    ///< exactly one street ends here; the only turn is a U-turn
};

/// A TG node: a crossroad or dead end, with the geometry conflicts need.
struct TgNode
{
  core::Vec2 position{core::Vec2::Zero()};  ///< crossroad centre (the OSM node) [m]
  NodeKind kind{NodeKind::Crossroad};
  /// Lane ends are set back this far from the centre (at most 40 % of a short street), so
  /// the connectors (turns) lie inside this disc [m]. 0 for dead ends.
  double radius_m{0.0};
  std::int64_t osm_id{0};                  ///< OSM node id; 0 for generated maps
  std::vector<std::uint32_t> in_edges;     ///< TG edges (lanes) ending here
  std::vector<std::uint32_t> out_edges;    ///< TG edges (lanes) starting here
  std::vector<std::uint32_t> gg_connectors;  ///< GG connector edges (in-lane -> out-lane) inside

  bool is_crossroad() const { return kind == NodeKind::Crossroad; }
  bool is_dead_end() const { return kind == NodeKind::DeadEnd; }
};

/// A TG edge: one directed lane between two TG nodes (thesis §5.1.2).
struct TgEdge
{
  std::uint32_t from{kInvalidId};
  std::uint32_t to{kInvalidId};
  /// Street centreline length between the two crossroad centres [m]: the routing cost. It is
  /// never below the straight distance between the nodes, so Euclidean distance is admissible.
  double length_m{0.0};
  double lane_length_m{0.0};  ///< length of this lane's GG polyline (set back, offset) [m]
  double width_m{0.0};        ///< lane width [m]
  std::uint32_t street{kInvalidId};  ///< index into TopologicalGraph::streets()
  bool forward{true};         ///< true if driven along the street's digitised direction
  /// Lateral slot across the street, 0 = right edge seen along the street's forward direction.
  std::uint8_t slot{0};
  std::vector<std::uint32_t> gg_edges;  ///< GG lane edges, in travel order
  std::vector<std::uint32_t> gg_nodes;  ///< GG nodes, in travel order (gg_edges.size() + 1)
  /// TG edges of the laterally adjacent lanes of the same street (either direction); symmetric.
  std::vector<std::uint32_t> adjacent;
  /// Nearest opposite-direction lane of the same street, kInvalidId on a one-way street.
  std::uint32_t reverse_lane{kInvalidId};

  bool has_reverse_lane() const { return reverse_lane != kInvalidId; }
};

/// A street: the stretch of road between two TG nodes, carrying one or more lanes.
struct TgStreet
{
  std::uint32_t from{kInvalidId};          ///< TG node at the start of the centreline
  std::uint32_t to{kInvalidId};            ///< TG node at the end of the centreline
  std::vector<core::Vec2> centreline;      ///< from the `from` centre to the `to` centre [m]
  std::string highway;                     ///< OSM highway class ("residential" for grids)
  std::int64_t osm_way_id{0};              ///< first OSM way of the street; 0 if generated
  std::vector<std::uint32_t> lanes;        ///< TG edges on this street, by slot
};

/// Topological Graph (thesis §5.1): dense ids 0..n-1 for nodes (= core::CrossroadId) and edges.
/// Immutable after construction; safe to share between threads for reading.
class TopologicalGraph
{
public:
  TopologicalGraph() = default;
  TopologicalGraph(std::vector<TgNode> nodes, std::vector<TgEdge> edges,
                   std::vector<TgStreet> streets);

  std::size_t num_nodes() const { return nodes_.size(); }
  std::size_t num_edges() const { return edges_.size(); }
  const TgNode & node(std::uint32_t id) const { return nodes_.at(id); }
  const TgEdge & edge(std::uint32_t id) const { return edges_.at(id); }
  const std::vector<TgNode> & nodes() const { return nodes_; }
  const std::vector<TgEdge> & edges() const { return edges_; }
  const std::vector<TgStreet> & streets() const { return streets_; }

  std::size_t num_crossroads() const;
  std::size_t num_dead_ends() const;
  /// Id of the node closest to `p` (linear scan); kInvalidId on an empty graph.
  std::uint32_t nearest_node(const core::Vec2 & p) const;
  /// Whether lane `in` then lane `out` turns back along the street it came by.
  bool is_u_turn(std::uint32_t in, std::uint32_t out) const
  {
    return edge(in).street == edge(out).street && edge(in).forward != edge(out).forward;
  }

private:
  std::vector<TgNode> nodes_;
  std::vector<TgEdge> edges_;
  std::vector<TgStreet> streets_;
};

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__TOPOLOGICAL_GRAPH_HPP_
