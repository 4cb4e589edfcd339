#ifndef COOPNAV__ROUTING__DSTAR_LITE_HPP_
#define COOPNAV__ROUTING__DSTAR_LITE_HPP_

#include <cstdint>
#include <optional>
#include <functional>
#include <queue>
#include <tuple>
#include <vector>

#include "coopnav/map/topological_graph.hpp"
#include "coopnav/routing/routing.hpp"

namespace coopnav::routing
{

/// D* Lite (Koenig & Likhachev, "D* Lite", AAAI 2002, optimised version, Fig. 4) on the TG:
/// searches backwards from a fixed goal, keeps its g/rhs values between calls, and repairs
/// only what a blocking, an unblocking or a moved start invalidates (thesis §5.2: "when a
/// crossroad or street becomes blocked"). Cost = TgEdge::length_m, heuristic = straight line.
///
/// Not thread-safe; the graph must outlive the planner. Memory O(nodes).
class DStarLite
{
public:
  /// \pre start and goal are valid node ids of `tg`.
  DStarLite(const map::TopologicalGraph & tg, std::uint32_t start, std::uint32_t goal);

  /// Marks a TG edge (lane) blocked or free. No-op if unchanged.
  void set_edge_blocked(std::uint32_t edge, bool blocked);
  /// Marks a TG node (crossroad) blocked or free: all its lanes become unusable / usable.
  void set_node_blocked(std::uint32_t node, bool blocked);
  /// The vehicle reached (or was placed at) another node; the goal stays.
  void move_start(std::uint32_t node);

  /// Shortest route from the current start to the goal under the current blockings, or
  /// std::nullopt if none (including a blocked start or goal). Repairs incrementally.
  std::optional<Route> plan();

  std::uint32_t start() const { return start_; }
  std::uint32_t goal() const { return goal_; }
  const Blockage & blockage() const { return blocked_; }
  /// Vertex expansions made by the last plan() call.
  std::size_t last_expansions() const { return last_expansions_; }
  /// Vertex expansions since construction.
  std::size_t total_expansions() const { return total_expansions_; }

private:
  using Key = std::pair<double, double>;

  double heuristic(std::uint32_t a, std::uint32_t b) const;
  double cost(std::uint32_t edge) const;
  Key calc_key(std::uint32_t v) const;
  double best_rhs(std::uint32_t v) const;
  void update_vertex(std::uint32_t v);
  void queue_insert(std::uint32_t v, const Key & k);
  void queue_remove(std::uint32_t v);
  void edge_cost_changed(std::uint32_t edge);
  void compute_shortest_path();

  const map::TopologicalGraph & tg_;
  std::uint32_t start_;
  std::uint32_t last_;
  std::uint32_t goal_;
  double km_{0.0};
  std::vector<double> g_;
  std::vector<double> rhs_;
  std::vector<Key> key_;
  std::vector<char> in_queue_;
  // Lazy binary heap: an entry is live only if its key equals key_[v] and in_queue_[v] is set;
  // stale entries are dropped when they reach the top (cheaper than an ordered set here).
  using Entry = std::tuple<double, double, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue_;
  bool top_live(Entry & top);
  Blockage blocked_;
  std::size_t last_expansions_{0};
  std::size_t total_expansions_{0};
};

}  // namespace coopnav::routing

#endif  // COOPNAV__ROUTING__DSTAR_LITE_HPP_
