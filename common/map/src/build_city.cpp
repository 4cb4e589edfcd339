// Street network -> Geometric Graph + Topological Graph (thesis §5.1).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "coopnav/map/city_map.hpp"
#include "map__polyline.hpp"

namespace coopnav::map
{
namespace
{

constexpr double kMinStreetLengthM = 0.01;
// A lane keeps at least 20 % of its street, so very short streets between close crossroads
// (dual carriageways, slip roads) do not vanish when both ends are set back.
constexpr double kMaxSetbackFraction = 0.4;

struct CandidateLane
{
  std::uint32_t street;  // index into StreetNetwork::streets
  bool forward;
  int slot;
  std::uint32_t from;
  std::uint32_t to;
};

// Tarjan's strongly connected components, iterative (city graphs have long chains).
std::vector<std::uint32_t> strong_components(const std::vector<std::vector<std::uint32_t>> & adj,
                                             std::size_t & count)
{
  constexpr std::uint32_t kUnset = kInvalidId;
  const std::size_t n = adj.size();
  std::vector<std::uint32_t> index(n, kUnset), low(n, 0), comp(n, kUnset);
  std::vector<char> on_stack(n, 0);
  std::vector<std::uint32_t> stack;
  struct Frame
  {
    std::uint32_t v;
    std::size_t next;
  };
  std::vector<Frame> calls;
  std::uint32_t counter = 0;
  count = 0;
  for (std::uint32_t root = 0; root < n; ++root) {
    if (index[root] != kUnset) {
      continue;
    }
    index[root] = low[root] = counter++;
    stack.push_back(root);
    on_stack[root] = 1;
    calls.push_back({root, 0});
    while (!calls.empty()) {
      const std::uint32_t v = calls.back().v;
      if (calls.back().next < adj[v].size()) {
        const std::uint32_t w = adj[v][calls.back().next++];
        if (index[w] == kUnset) {
          index[w] = low[w] = counter++;
          stack.push_back(w);
          on_stack[w] = 1;
          calls.push_back({w, 0});
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      if (low[v] == index[v]) {
        std::uint32_t w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = 0;
          comp[w] = static_cast<std::uint32_t>(count);
        } while (w != v);
        ++count;
      }
      calls.pop_back();
      if (!calls.empty()) {
        low[calls.back().v] = std::min(low[calls.back().v], low[v]);
      }
    }
  }
  return comp;
}

struct UnionFind
{
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x)
  {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b)
  {
    a = find(a);
    b = find(b);
    if (a != b) {
      parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<std::uint32_t> parent;
};

double heading_of(const core::Vec2 & a, const core::Vec2 & b)
{
  const core::Vec2 d = b - a;
  return std::atan2(d.y(), d.x());
}

}  // namespace

CityMap::CityMap(std::string source, GeometricGraph gg, TopologicalGraph tg, LoadReport report,
                 LocalProjection projection, const StopLineParams & stop_lines)
: source_(std::move(source)),
  gg_(std::move(gg)),
  tg_(std::move(tg)),
  report_(std::move(report)),
  projection_(projection),
  stop_line_params_(stop_lines),
  limits_(compute_crossroad_limits(gg_, tg_, stop_line_params_))
{
  report_.stop_lines = report_.stop_lines_set_back = report_.stop_lines_capped = 0;
  report_.clear_points_capped = 0;
  report_.max_stop_setback_m = 0.0;
  for (std::uint32_t e = 0; e < tg_.num_edges(); ++e) {
    const LaneCrossroadLimits & lim = limits_[e];
    if (tg_.node(tg_.edge(e).to).is_crossroad()) {
      ++report_.stop_lines;
      report_.stop_lines_set_back += lim.stop_setback_m > 0.0 ? 1 : 0;
      report_.stop_lines_capped += lim.stop_capped ? 1 : 0;
      report_.max_stop_setback_m = std::max(report_.max_stop_setback_m, lim.stop_setback_m);
    }
    report_.clear_points_capped += lim.clear_capped ? 1 : 0;
  }
  bool first = true;
  auto grow = [&](const core::Vec2 & p) {
    if (first) {
      bbox_.min = bbox_.max = p;
      first = false;
    }
    bbox_.min = bbox_.min.cwiseMin(p);
    bbox_.max = bbox_.max.cwiseMax(p);
  };
  for (const auto & n : gg_.nodes()) {
    grow(n.position);
  }
  for (const auto & n : tg_.nodes()) {
    grow(n.position);
  }
}

CityMap build_city(const StreetNetwork & net, const std::string & source,
                   const LocalProjection & projection, LoadReport report,
                   const StopLineParams & stop_lines)
{
  report.source = source;
  const std::size_t num_nodes = net.nodes.size();

  // 1. Clean centrelines and list candidate lanes (right-hand traffic: forward lanes on the
  //    right of the centreline seen along the street, slot 0 = right edge).
  std::vector<detail::Polyline> centre(net.streets.size());
  std::vector<double> centre_len(net.streets.size(), 0.0);
  std::vector<CandidateLane> lanes;
  for (std::uint32_t s = 0; s < net.streets.size(); ++s) {
    const StreetSpec & st = net.streets[s];
    if (st.from >= num_nodes || st.to >= num_nodes) {
      throw MapError(source + ": street " + std::to_string(s) + " refers to a missing node");
    }
    centre[s] = detail::dedupe(st.centreline);
    centre_len[s] = detail::length(centre[s]);
    const int n = std::max(0, st.forward_lanes) + std::max(0, st.backward_lanes);
    if (centre[s].size() < 2 || centre_len[s] < kMinStreetLengthM || n == 0) {
      ++report.degenerate_streets;
      continue;
    }
    for (int i = 0; i < st.forward_lanes; ++i) {
      lanes.push_back({s, true, i, st.from, st.to});
    }
    for (int i = 0; i < st.backward_lanes; ++i) {
      lanes.push_back({s, false, n - 1 - i, st.to, st.from});
    }
  }
  report.candidate_nodes = num_nodes;
  report.candidate_lanes = lanes.size();
  std::vector<std::vector<std::size_t>> lanes_of_street(net.streets.size());
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    lanes_of_street[lanes[i].street].push_back(i);
  }

  // 2. Keep the largest strongly connected component, so every start/goal pair is routable.
  std::vector<std::vector<std::uint32_t>> adj(num_nodes);
  for (const auto & l : lanes) {
    adj[l.from].push_back(l.to);
  }
  std::size_t num_comps = 0;
  const std::vector<std::uint32_t> comp = strong_components(adj, num_comps);
  report.strong_components = num_comps;
  std::vector<std::size_t> comp_nodes(num_comps, 0), comp_lanes(num_comps, 0);
  for (std::uint32_t v = 0; v < num_nodes; ++v) {
    ++comp_nodes[comp[v]];
  }
  for (const auto & l : lanes) {
    if (comp[l.from] == comp[l.to]) {
      ++comp_lanes[comp[l.from]];
    }
  }
  std::uint32_t best = kInvalidId;
  for (std::uint32_t v = 0; v < num_nodes; ++v) {  // scan by node so ties go to the first node
    const std::uint32_t c = comp[v];
    if (comp_lanes[c] == 0) {
      continue;
    }
    if (best == kInvalidId || comp_nodes[c] > comp_nodes[best] ||
        (comp_nodes[c] == comp_nodes[best] && comp_lanes[c] > comp_lanes[best])) {
      best = c;
    }
  }
  if (best == kInvalidId) {
    throw MapError(source +
                   ": no strongly connected drivable network (no street can be driven both ways "
                   "or around a loop)");
  }

  std::vector<std::uint32_t> node_new(num_nodes, kInvalidId);
  std::uint32_t kept_nodes = 0;
  for (std::uint32_t v = 0; v < num_nodes; ++v) {
    if (comp[v] == best) {
      node_new[v] = kept_nodes++;
    }
  }
  std::vector<char> lane_kept(lanes.size(), 0);
  std::vector<std::uint32_t> street_new(net.streets.size(), kInvalidId);
  std::uint32_t kept_streets = 0;
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    lane_kept[i] = comp[lanes[i].from] == best && comp[lanes[i].to] == best;
  }
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    if (lane_kept[i] && street_new[lanes[i].street] == kInvalidId) {
      street_new[lanes[i].street] = kept_streets++;
    }
  }

  // 3. Report what was dropped, grouped into parts joined by dropped lanes.
  {
    UnionFind uf(num_nodes);
    for (std::size_t i = 0; i < lanes.size(); ++i) {
      if (node_new[lanes[i].from] == kInvalidId && node_new[lanes[i].to] == kInvalidId) {
        uf.unite(lanes[i].from, lanes[i].to);
      }
    }
    std::vector<std::uint32_t> part_of(num_nodes, kInvalidId);
    std::vector<DroppedPart> parts;
    for (std::uint32_t v = 0; v < num_nodes; ++v) {
      if (node_new[v] != kInvalidId) {
        continue;
      }
      const std::uint32_t root = uf.find(v);
      if (part_of[root] == kInvalidId) {
        part_of[root] = static_cast<std::uint32_t>(parts.size());
        parts.push_back({});
        parts.back().sample_osm_node = net.nodes[v].osm_id;
      }
      ++parts[part_of[root]].nodes;
      ++report.dropped_nodes;
    }
    for (std::size_t i = 0; i < lanes.size(); ++i) {
      if (lane_kept[i]) {
        continue;
      }
      ++report.dropped_lanes;
      report.dropped_lane_length_m += centre_len[lanes[i].street];
      const bool from_dropped = node_new[lanes[i].from] == kInvalidId;
      const std::uint32_t v = from_dropped ? lanes[i].from : lanes[i].to;
      DroppedPart & part = parts[part_of[uf.find(v)]];
      ++part.lanes;
      part.lane_length_m += centre_len[lanes[i].street];
      part.attached = part.attached || node_new[lanes[i].from] != kInvalidId ||
                      node_new[lanes[i].to] != kInvalidId;
    }
    std::stable_sort(parts.begin(), parts.end(), [](const DroppedPart & a, const DroppedPart & b) {
      return a.nodes != b.nodes ? a.nodes > b.nodes : a.lanes > b.lanes;
    });
    report.dropped_parts = std::move(parts);
  }

  // 4. TG nodes: kind from the kept degree, crossroad radius from the widest street.
  std::vector<TgNode> tg_nodes(kept_nodes);
  std::vector<int> degree(kept_nodes, 0);
  for (std::uint32_t v = 0; v < num_nodes; ++v) {
    if (node_new[v] != kInvalidId) {
      tg_nodes[node_new[v]].position = net.nodes[v].position;
      tg_nodes[node_new[v]].osm_id = net.nodes[v].osm_id;
    }
  }
  std::vector<std::uint32_t> street_old(kept_streets);
  for (std::uint32_t s = 0; s < net.streets.size(); ++s) {
    if (street_new[s] == kInvalidId) {
      continue;
    }
    street_old[street_new[s]] = s;
    const StreetSpec & st = net.streets[s];
    const double half_width = 0.5 * (st.forward_lanes + st.backward_lanes) * st.lane_width_m;
    for (const std::uint32_t end : {st.from, st.to}) {
      const std::uint32_t v = node_new[end];
      ++degree[v];
      tg_nodes[v].radius_m = std::max(tg_nodes[v].radius_m, half_width);
    }
  }
  for (std::uint32_t v = 0; v < kept_nodes; ++v) {
    if (degree[v] == 1) {
      tg_nodes[v].kind = NodeKind::DeadEnd;
      tg_nodes[v].radius_m = 0.0;
    }
  }

  // 5. Lanes: set back, offset, cut into GG pieces.
  std::vector<TgEdge> tg_edges;
  std::vector<TgStreet> tg_streets(kept_streets);
  std::vector<GgNode> gg_nodes;
  std::vector<GgEdge> gg_edges;
  // GG lane edges of each TG edge indexed by the piece of the (shared) trimmed centreline.
  std::vector<std::vector<std::uint32_t>> pieces_by_centre_index;
  std::vector<int> tg_slot;
  for (std::uint32_t ks = 0; ks < kept_streets; ++ks) {
    const std::uint32_t s = street_old[ks];
    const StreetSpec & st = net.streets[s];
    TgStreet & tst = tg_streets[ks];
    tst.from = node_new[st.from];
    tst.to = node_new[st.to];
    tst.centreline = centre[s];
    tst.highway = st.highway;
    tst.osm_way_id = st.osm_way_id;

    const double len = centre_len[s];
    const double back_from = std::min(tg_nodes[tst.from].radius_m, kMaxSetbackFraction * len);
    const double back_to = std::min(tg_nodes[tst.to].radius_m, kMaxSetbackFraction * len);
    const detail::Polyline trimmed = detail::trim(centre[s], back_from, len - back_to);
    const int n = st.forward_lanes + st.backward_lanes;
    const double total_width = n * st.lane_width_m;
    const double chord = (net.nodes[st.to].position - net.nodes[st.from].position).norm();

    for (const std::size_t i : lanes_of_street[s]) {
      if (!lane_kept[i]) {
        continue;
      }
      const CandidateLane & cl = lanes[i];
      const double left = -0.5 * total_width + (cl.slot + 0.5) * st.lane_width_m;
      detail::Polyline poly = detail::offset_left(trimmed, left);
      if (!cl.forward) {
        std::reverse(poly.begin(), poly.end());
      }
      const auto e = static_cast<std::uint32_t>(tg_edges.size());
      TgEdge edge;
      edge.from = node_new[cl.from];
      edge.to = node_new[cl.to];
      edge.length_m = std::max(len, chord);
      edge.lane_length_m = detail::length(poly);
      edge.width_m = st.lane_width_m;
      edge.street = ks;
      edge.forward = cl.forward;
      edge.slot = static_cast<std::uint8_t>(cl.slot);
      const std::size_t pieces = poly.size() - 1;
      std::vector<std::uint32_t> by_centre(pieces, kInvalidId);
      for (std::size_t k = 0; k < poly.size(); ++k) {
        edge.gg_nodes.push_back(static_cast<std::uint32_t>(gg_nodes.size()));
        GgNode gn;
        gn.position = poly[k];
        gn.tg_edge = e;
        gg_nodes.push_back(gn);
      }
      for (std::size_t k = 0; k < pieces; ++k) {
        GgEdge ge;
        ge.from = edge.gg_nodes[k];
        ge.to = edge.gg_nodes[k + 1];
        ge.length_m = (poly[k + 1] - poly[k]).norm();
        ge.width_m = st.lane_width_m;
        ge.heading_rad = heading_of(poly[k], poly[k + 1]);
        ge.kind = GgEdgeKind::Lane;
        ge.tg_edge = e;
        const auto id = static_cast<std::uint32_t>(gg_edges.size());
        edge.gg_edges.push_back(id);
        by_centre[cl.forward ? k : pieces - 1 - k] = id;
        gg_edges.push_back(ge);
      }
      tst.lanes.push_back(e);
      tg_edges.push_back(std::move(edge));
      pieces_by_centre_index.push_back(std::move(by_centre));
      tg_slot.push_back(cl.slot);
    }
    std::sort(tst.lanes.begin(), tst.lanes.end(),
              [&](std::uint32_t a, std::uint32_t b) { return tg_slot[a] < tg_slot[b]; });
  }

  // 6. Links between laterally adjacent lanes of a street, and the nearest reverse lane.
  for (const TgStreet & tst : tg_streets) {
    for (std::size_t i = 0; i + 1 < tst.lanes.size(); ++i) {
      const std::uint32_t a = tst.lanes[i];
      const std::uint32_t b = tst.lanes[i + 1];
      if (tg_slot[b] - tg_slot[a] != 1) {
        continue;
      }
      tg_edges[a].adjacent.push_back(b);
      tg_edges[b].adjacent.push_back(a);
      const auto & pa = pieces_by_centre_index[a];
      const auto & pb = pieces_by_centre_index[b];
      for (std::size_t k = 0; k < std::min(pa.size(), pb.size()); ++k) {
        gg_edges[pa[k]].adjacent.push_back(pb[k]);
        gg_edges[pb[k]].adjacent.push_back(pa[k]);
      }
    }
    for (const std::uint32_t a : tst.lanes) {
      int best_gap = 1 << 20;
      for (const std::uint32_t b : tst.lanes) {
        if (tg_edges[b].forward != tg_edges[a].forward &&
            std::abs(tg_slot[b] - tg_slot[a]) < best_gap) {
          best_gap = std::abs(tg_slot[b] - tg_slot[a]);
          tg_edges[a].reverse_lane = b;
        }
      }
    }
  }

  // 7. Incidence, then one straight connector per (in-lane, out-lane) pair at each node:
  //    the TG is node-based, so every turn (U-turns included) is allowed.
  for (std::uint32_t e = 0; e < tg_edges.size(); ++e) {
    tg_nodes[tg_edges[e].from].out_edges.push_back(e);
    tg_nodes[tg_edges[e].to].in_edges.push_back(e);
  }
  std::size_t connectors = 0;
  for (std::uint32_t v = 0; v < kept_nodes; ++v) {
    for (const std::uint32_t ein : tg_nodes[v].in_edges) {
      for (const std::uint32_t eout : tg_nodes[v].out_edges) {
        GgEdge ge;
        ge.from = tg_edges[ein].gg_nodes.back();
        ge.to = tg_edges[eout].gg_nodes.front();
        ge.length_m = (gg_nodes[ge.to].position - gg_nodes[ge.from].position).norm();
        ge.width_m = tg_edges[eout].width_m;
        ge.heading_rad = ge.length_m > 0.0
                           ? heading_of(gg_nodes[ge.from].position, gg_nodes[ge.to].position)
                           : gg_edges[tg_edges[eout].gg_edges.front()].heading_rad;
        ge.kind = GgEdgeKind::Connector;
        ge.tg_node = v;
        tg_nodes[v].gg_connectors.push_back(static_cast<std::uint32_t>(gg_edges.size()));
        gg_edges.push_back(ge);
        ++connectors;
      }
    }
  }
  for (std::uint32_t id = 0; id < gg_edges.size(); ++id) {
    gg_nodes[gg_edges[id].from].out_edges.push_back(id);
    gg_nodes[gg_edges[id].to].in_edges.push_back(id);
  }

  report.tg_nodes = tg_nodes.size();
  report.tg_edges = tg_edges.size();
  report.dead_ends = static_cast<std::size_t>(
    std::count(degree.begin(), degree.end(), 1));
  report.crossroads = report.tg_nodes - report.dead_ends;
  report.streets = tg_streets.size();
  report.gg_nodes = gg_nodes.size();
  report.gg_edges = gg_edges.size();
  report.gg_connectors = connectors;
  report.lane_length_m = 0.0;
  for (const auto & e : tg_edges) {
    report.lane_length_m += e.length_m;
  }

  return CityMap(source, GeometricGraph(std::move(gg_nodes), std::move(gg_edges)),
                 TopologicalGraph(std::move(tg_nodes), std::move(tg_edges), std::move(tg_streets)),
                 std::move(report), projection, stop_lines);
}

}  // namespace coopnav::map
