#include <algorithm>
#include <functional>
#include <limits>
#include <queue>

#include "coopnav/routing/routing.hpp"

namespace coopnav::routing
{

bool Blockage::usable(const map::TopologicalGraph & tg, std::uint32_t e) const
{
  const map::TgEdge & edge = tg.edge(e);
  return !this->edge(e) && !node(edge.from) && !node(edge.to);
}

namespace
{

std::optional<Route> best_first(const map::TopologicalGraph & tg, std::uint32_t from,
                                std::uint32_t to, const Blockage * blocked, SearchStats * stats,
                                bool use_heuristic)
{
  const std::size_t n = tg.num_nodes();
  if (from >= n || to >= n) {
    return std::nullopt;
  }
  const Blockage none;
  const Blockage & b = blocked != nullptr ? *blocked : none;
  if (b.node(from) || b.node(to)) {
    return std::nullopt;
  }
  const core::Vec2 goal = tg.node(to).position;
  auto h = [&](std::uint32_t v) {
    return use_heuristic ? (tg.node(v).position - goal).norm() : 0.0;
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> g(n, kInf);
  std::vector<std::uint32_t> parent(n, map::kInvalidId);
  std::vector<char> closed(n, 0);
  using Item = std::pair<double, std::uint32_t>;  // (f, node): ties go to the lower id
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  g[from] = 0.0;
  open.push({h(from), from});
  std::size_t expansions = 0;
  bool found = false;
  while (!open.empty()) {
    const std::uint32_t u = open.top().second;
    open.pop();
    if (closed[u]) {
      continue;  // stale entry
    }
    closed[u] = 1;
    ++expansions;
    if (u == to) {
      found = true;
      break;
    }
    for (const std::uint32_t e : tg.node(u).out_edges) {
      if (!b.usable(tg, e)) {
        continue;
      }
      const map::TgEdge & edge = tg.edge(e);
      const double ng = g[u] + edge.length_m;
      if (ng < g[edge.to]) {
        g[edge.to] = ng;
        parent[edge.to] = e;
        open.push({ng + h(edge.to), edge.to});
      }
    }
  }
  if (stats != nullptr) {
    stats->expansions = expansions;
  }
  if (!found) {
    return std::nullopt;
  }
  Route route;
  route.cost_m = g[to];
  for (std::uint32_t v = to; v != from;) {
    const std::uint32_t e = parent[v];
    route.edges.push_back(e);
    v = tg.edge(e).from;
  }
  std::reverse(route.edges.begin(), route.edges.end());
  route.nodes.push_back(from);
  for (const std::uint32_t e : route.edges) {
    route.nodes.push_back(tg.edge(e).to);
  }
  return route;
}

}  // namespace

std::optional<Route> astar(const map::TopologicalGraph & tg, std::uint32_t from, std::uint32_t to,
                           const Blockage * blocked, SearchStats * stats)
{
  return best_first(tg, from, to, blocked, stats, true);
}

std::optional<Route> dijkstra(const map::TopologicalGraph & tg, std::uint32_t from,
                              std::uint32_t to, const Blockage * blocked, SearchStats * stats)
{
  return best_first(tg, from, to, blocked, stats, false);
}

}  // namespace coopnav::routing
