#include "coopnav/routing/dstar_lite.hpp"

#include <algorithm>
#include <limits>

namespace coopnav::routing
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
}

DStarLite::DStarLite(const map::TopologicalGraph & tg, std::uint32_t start, std::uint32_t goal)
: tg_(tg),
  start_(start),
  last_(start),
  goal_(goal),
  g_(tg.num_nodes(), kInf),
  rhs_(tg.num_nodes(), kInf),
  key_(tg.num_nodes(), Key{kInf, kInf}),
  in_queue_(tg.num_nodes(), 0)
{
  blocked_.edge_blocked.assign(tg.num_edges(), 0);
  blocked_.node_blocked.assign(tg.num_nodes(), 0);
  rhs_.at(goal_) = 0.0;
  (void)g_.at(start_);
  queue_insert(goal_, calc_key(goal_));
}

double DStarLite::heuristic(std::uint32_t a, std::uint32_t b) const
{
  return (tg_.node(a).position - tg_.node(b).position).norm();
}

double DStarLite::cost(std::uint32_t edge) const
{
  return blocked_.usable(tg_, edge) ? tg_.edge(edge).length_m : kInf;
}

DStarLite::Key DStarLite::calc_key(std::uint32_t v) const
{
  const double m = std::min(g_[v], rhs_[v]);
  return {m + heuristic(start_, v) + km_, m};
}

double DStarLite::best_rhs(std::uint32_t v) const
{
  if (v == goal_) {
    return 0.0;
  }
  double best = kInf;
  for (const std::uint32_t e : tg_.node(v).out_edges) {
    best = std::min(best, cost(e) + g_[tg_.edge(e).to]);
  }
  return best;
}

void DStarLite::queue_insert(std::uint32_t v, const Key & k)
{
  if (in_queue_[v] && key_[v] == k) {
    return;
  }
  key_[v] = k;
  in_queue_[v] = 1;
  queue_.push({k.first, k.second, v});
  // Stale entries with large keys may never reach the top: compact now and then so a
  // long-lived planner's memory stays O(nodes).
  if (queue_.size() > 4 * in_queue_.size() + 64) {
    std::vector<Entry> live;
    for (std::uint32_t u = 0; u < in_queue_.size(); ++u) {
      if (in_queue_[u]) {
        live.emplace_back(key_[u].first, key_[u].second, u);
      }
    }
    queue_ = decltype(queue_)(std::greater<Entry>(), std::move(live));
  }
}

void DStarLite::queue_remove(std::uint32_t v) { in_queue_[v] = 0; }

bool DStarLite::top_live(Entry & top)
{
  while (!queue_.empty()) {
    top = queue_.top();
    const std::uint32_t v = std::get<2>(top);
    if (in_queue_[v] && key_[v] == Key{std::get<0>(top), std::get<1>(top)}) {
      return true;
    }
    queue_.pop();  // stale
  }
  return false;
}

void DStarLite::update_vertex(std::uint32_t v)
{
  if (g_[v] != rhs_[v]) {
    queue_insert(v, calc_key(v));
  } else {
    queue_remove(v);
  }
}

void DStarLite::compute_shortest_path()
{
  last_expansions_ = 0;
  // "<=" (not "<") also settles vertices tied with the start, so that extracting the whole
  // route by argmin(c + g) below follows consistent values, not just its first step.
  Entry top;
  while (top_live(top)) {
    const Key k_old{std::get<0>(top), std::get<1>(top)};
    const Key k_start = calc_key(start_);
    if (!(k_old <= k_start) && rhs_[start_] == g_[start_]) {
      break;
    }
    const std::uint32_t u = std::get<2>(top);
    const Key k_new = calc_key(u);
    ++last_expansions_;
    if (k_old < k_new) {
      queue_insert(u, k_new);
    } else if (g_[u] > rhs_[u]) {
      g_[u] = rhs_[u];
      queue_remove(u);
      for (const std::uint32_t e : tg_.node(u).in_edges) {
        const std::uint32_t s = tg_.edge(e).from;
        if (s != goal_) {
          rhs_[s] = std::min(rhs_[s], cost(e) + g_[u]);
        }
        update_vertex(s);
      }
    } else {
      g_[u] = kInf;
      // Recomputing rhs from the successors (instead of the paper's equality test) is exact
      // with floating point and with parallel lanes between the same two crossroads.
      rhs_[u] = best_rhs(u);
      update_vertex(u);
      for (const std::uint32_t e : tg_.node(u).in_edges) {
        const std::uint32_t s = tg_.edge(e).from;
        rhs_[s] = best_rhs(s);
        update_vertex(s);
      }
    }
  }
  total_expansions_ += last_expansions_;
}

void DStarLite::edge_cost_changed(std::uint32_t edge)
{
  const std::uint32_t u = tg_.edge(edge).from;
  rhs_[u] = best_rhs(u);
  update_vertex(u);
}

void DStarLite::set_edge_blocked(std::uint32_t edge, bool blocked)
{
  if (static_cast<bool>(blocked_.edge_blocked.at(edge)) == blocked) {
    return;
  }
  km_ += heuristic(last_, start_);
  last_ = start_;
  blocked_.edge_blocked[edge] = blocked ? 1 : 0;
  edge_cost_changed(edge);
}

void DStarLite::set_node_blocked(std::uint32_t node, bool blocked)
{
  if (static_cast<bool>(blocked_.node_blocked.at(node)) == blocked) {
    return;
  }
  km_ += heuristic(last_, start_);
  last_ = start_;
  blocked_.node_blocked[node] = blocked ? 1 : 0;
  for (const std::uint32_t e : tg_.node(node).in_edges) {
    edge_cost_changed(e);
  }
  for (const std::uint32_t e : tg_.node(node).out_edges) {
    edge_cost_changed(e);
  }
}

void DStarLite::move_start(std::uint32_t node)
{
  (void)g_.at(node);
  start_ = node;
}

std::optional<Route> DStarLite::plan()
{
  if (blocked_.node(start_) || blocked_.node(goal_)) {
    last_expansions_ = 0;
    return std::nullopt;
  }
  compute_shortest_path();
  if (g_[start_] == kInf && start_ != goal_) {
    return std::nullopt;
  }
  Route route;
  route.nodes.push_back(start_);
  std::uint32_t v = start_;
  // A simple route visits each node once; more steps would mean inconsistent values.
  for (std::size_t step = 0; v != goal_; ++step) {
    if (step > tg_.num_nodes()) {
      return std::nullopt;
    }
    std::uint32_t best_e = map::kInvalidId;
    double best = kInf;
    for (const std::uint32_t e : tg_.node(v).out_edges) {
      const double c = cost(e) + g_[tg_.edge(e).to];
      if (c < best) {
        best = c;
        best_e = e;
      }
    }
    if (best_e == map::kInvalidId) {
      return std::nullopt;
    }
    route.edges.push_back(best_e);
    route.cost_m += tg_.edge(best_e).length_m;
    v = tg_.edge(best_e).to;
    route.nodes.push_back(v);
  }
  return route;
}

}  // namespace coopnav::routing
