#ifndef COOPNAV__MAP__GEOMETRIC_GRAPH_HPP_
#define COOPNAV__MAP__GEOMETRIC_GRAPH_HPP_

#include <cstdint>
#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/map/topological_graph.hpp"

namespace coopnav::map
{

/// Kind of a GG edge.
enum class GgEdgeKind : std::uint8_t
{
  Lane = 0,       ///< a straight piece of a lane polyline
  Connector = 1,  ///< a turn inside a crossroad, from the end of one lane to the start of another
};

/// A GG node: a vertex of a lane polyline.
struct GgNode
{
  core::Vec2 position{core::Vec2::Zero()};  ///< [m]
  std::uint32_t tg_edge{kInvalidId};        ///< lane (TG edge) this vertex belongs to
  std::vector<std::uint32_t> in_edges;
  std::vector<std::uint32_t> out_edges;
};

/// A GG edge: one straight directed piece of lane or one crossroad connector (thesis §5.1.2:
/// length L, width, direction, links to the adjacent lanes of the same street).
struct GgEdge
{
  std::uint32_t from{kInvalidId};
  std::uint32_t to{kInvalidId};
  double length_m{0.0};
  double width_m{0.0};
  double heading_rad{0.0};  ///< direction of travel, counter-clockwise from +x
  GgEdgeKind kind{GgEdgeKind::Lane};
  std::uint32_t tg_edge{kInvalidId};  ///< owning lane (Lane kind), else kInvalidId
  std::uint32_t tg_node{kInvalidId};  ///< crossroad (Connector kind), else kInvalidId
  /// Lane kind: GG edges of the laterally adjacent lanes alongside this piece (same street,
  /// same centreline segment, either direction). Symmetric. Empty for connectors.
  std::vector<std::uint32_t> adjacent;
};

/// Geometric Graph (thesis §5.1): the polygonal spine of every lane plus the turns between
/// lanes at crossroads. Immutable after construction.
class GeometricGraph
{
public:
  GeometricGraph() = default;
  GeometricGraph(std::vector<GgNode> nodes, std::vector<GgEdge> edges);

  std::size_t num_nodes() const { return nodes_.size(); }
  std::size_t num_edges() const { return edges_.size(); }
  const GgNode & node(std::uint32_t id) const { return nodes_.at(id); }
  const GgEdge & edge(std::uint32_t id) const { return edges_.at(id); }
  const std::vector<GgNode> & nodes() const { return nodes_; }
  const std::vector<GgEdge> & edges() const { return edges_; }

private:
  std::vector<GgNode> nodes_;
  std::vector<GgEdge> edges_;
};

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__GEOMETRIC_GRAPH_HPP_
