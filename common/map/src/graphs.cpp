#include <limits>

#include "coopnav/map/geometric_graph.hpp"
#include "coopnav/map/topological_graph.hpp"

namespace coopnav::map
{

TopologicalGraph::TopologicalGraph(std::vector<TgNode> nodes, std::vector<TgEdge> edges,
                                   std::vector<TgStreet> streets)
: nodes_(std::move(nodes)), edges_(std::move(edges)), streets_(std::move(streets))
{
}

std::size_t TopologicalGraph::num_crossroads() const
{
  std::size_t n = 0;
  for (const auto & node : nodes_) {
    n += node.is_crossroad() ? 1 : 0;
  }
  return n;
}

std::size_t TopologicalGraph::num_dead_ends() const { return nodes_.size() - num_crossroads(); }

std::uint32_t TopologicalGraph::nearest_node(const core::Vec2 & p) const
{
  std::uint32_t best = kInvalidId;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0; i < nodes_.size(); ++i) {
    const double d2 = (nodes_[i].position - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
}

GeometricGraph::GeometricGraph(std::vector<GgNode> nodes, std::vector<GgEdge> edges)
: nodes_(std::move(nodes)), edges_(std::move(edges))
{
}

}  // namespace coopnav::map
