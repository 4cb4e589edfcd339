#include "coopnav/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>
#include <string>

#include "coopnav/core/angles.hpp"
#include "coopnav/core/types.hpp"
#include "coopnav/routing/routing.hpp"
#include "draw.hpp"

namespace coopnav::scenario
{
namespace
{

// A U-turn at a crossroad (back onto the street we came from); at a dead end it is the only
// way on and is allowed.
bool has_u_turn(const map::TopologicalGraph & tg, const map::Route & route)
{
  for (std::size_t i = 1; i < route.edges.size(); ++i) {
    if (tg.edge(route.edges[i - 1]).street == tg.edge(route.edges[i]).street &&
        tg.node(route.nodes[i]).is_crossroad()) {
      return true;
    }
  }
  return false;
}

bool too_long(const ScenarioParams & params, const map::Route & route)
{
  return params.max_route_m > 0.0 && route.cost_m > params.max_route_m;
}

constexpr double kLastResort = -1e13;

// Preference: a route in [min_route_m, max_route_m]; else the longest one below the minimum;
// else (everything is too long) the shortest one found; a route with a U-turn or a turn loop
// at a crossroad, or a turn in a short dead end, only if nothing else starts here.
double route_rank(const map::CityMap & city, const ScenarioParams & params, const map::Route & r)
{
  if (has_u_turn(city.tg(), r) || has_turn_loop(city, r) || has_short_dead_end_turn(city, r)) {
    return kLastResort - r.cost_m;  // some lanes only lead on through one
  }
  if (too_long(params, r)) {
    return -r.cost_m;  // below every acceptable route, shorter is better
  }
  return r.cost_m >= params.min_route_m ? 1e12 : r.cost_m;
}

struct DrawnRoute
{
  map::Route route;
  std::uint32_t goal{map::kInvalidId};
  double rank{0.0};
};

// The best of up to kAttempts routes from `start` to drawn goal lanes (route_rank); stops at
// the first acceptable one. Empty when no goal drawn is reachable.
std::optional<DrawnRoute> best_route_from(const map::CityMap & city,
                                          const ScenarioParams & params, Draw & draw,
                                          std::uint32_t start)
{
  constexpr int kAttempts = 200;
  const auto & tg = city.tg();
  const auto & first = tg.edge(start);
  std::optional<DrawnRoute> best;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    const auto goal = static_cast<std::uint32_t>(draw.index(tg.num_edges()));
    const auto & last = tg.edge(goal);
    if (goal == start || last.street == first.street || !has_room_to_stop(city, goal)) {
      continue;
    }
    auto middle = routing::astar(tg, first.to, last.from);
    if (!middle) {
      continue;
    }
    map::Route route;
    route.nodes.push_back(first.from);
    route.edges.push_back(start);
    route.nodes.insert(route.nodes.end(), middle->nodes.begin(), middle->nodes.end());
    route.edges.insert(route.edges.end(), middle->edges.begin(), middle->edges.end());
    route.edges.push_back(goal);
    route.nodes.push_back(last.to);
    route.cost_m = first.length_m + middle->cost_m + last.length_m;
    const double rank = route_rank(city, params, route);
    if (!best || rank > best->rank) {
      best = DrawnRoute{std::move(route), goal, rank};
    }
    if (best->rank >= 1e12) {
      break;
    }
  }
  return best;
}

std::string path_text(const std::vector<std::uint32_t> & nodes)
{
  std::string out;
  for (const auto n : nodes) {
    out += (out.empty() ? "" : "-") + std::to_string(n);
  }
  return out;
}

// The route through exactly `nodes`; on a street with several lanes from one node to the
// next, the first lane the node lists.
map::Route pinned_route(const map::CityMap & city, const std::vector<std::uint32_t> & nodes,
                        std::size_t index)
{
  const auto & tg = city.tg();
  const std::string where =
    "fleet.trips[" + std::to_string(index) + "] (" + path_text(nodes) + "): ";
  if (nodes.size() < 3) {
    throw ScenarioError(where + "needs at least 3 nodes (a start lane and a goal lane)");
  }
  for (const auto n : nodes) {
    if (n >= tg.num_nodes()) {
      throw ScenarioError(where + "no node " + std::to_string(n) + " on " + city.source() +
                          " (nodes 0.." + std::to_string(tg.num_nodes() - 1) + ")");
    }
  }
  map::Route route;
  route.nodes = nodes;
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    std::uint32_t lane = map::kInvalidId;
    for (const auto e : tg.node(nodes[k]).out_edges) {
      if (tg.edge(e).to == nodes[k + 1]) {
        lane = e;
        break;
      }
    }
    if (lane == map::kInvalidId) {
      throw ScenarioError(where + "no lane from node " + std::to_string(nodes[k]) + " to node " +
                          std::to_string(nodes[k + 1]) + " on " + city.source());
    }
    route.edges.push_back(lane);
    route.cost_m += tg.edge(lane).length_m;
  }
  return route;
}

}  // namespace

std::optional<double> goal_setback_m(const map::CityMap & city, std::uint32_t lane, double car_length_m)
{
  const auto & e = city.tg().edge(lane);
  const auto & limits = city.crossroad_limits(lane);
  if (city.tg().node(e.to).is_dead_end()) {
    if (limits.turn_round_capped || e.lane_length_m < limits.turn_round_setback_m + car_length_m) {
      return std::nullopt;
    }
    return limits.turn_round_setback_m;
  }
  if (!city.tg().node(e.to).is_crossroad()) {
    return 0.0;
  }
  if (limits.stop_capped || e.lane_length_m < limits.stop_setback_m + car_length_m) {
    return std::nullopt;
  }
  return limits.stop_setback_m;
}

bool has_room_to_stop(const map::CityMap & city, std::uint32_t lane)
{
  return goal_setback_m(city, lane, city.stop_line_params().car_length_m).has_value();
}

bool has_turn_loop(const map::CityMap & city, const map::Route & route)
{
  const auto & tg = city.tg();
  for (std::size_t i = 1; i < route.edges.size(); ++i) {
    if (!tg.node(route.nodes[i]).is_crossroad()) {
      continue;
    }
    if (map::turns_in_a_loop(city.gg(), tg, route.edges[i - 1], route.edges[i])) {
      return true;
    }
  }
  return false;
}

bool has_short_dead_end_turn(const map::CityMap & city, const map::Route & route)
{
  const auto & tg = city.tg();
  const double car_length_m = city.stop_line_params().car_length_m;
  for (std::size_t i = 1; i < route.edges.size(); ++i) {
    if (!tg.node(route.nodes[i]).is_dead_end()) {
      continue;
    }
    const std::uint32_t out = route.edges[i];
    const auto & way_out = tg.edge(out);
    const double stop_m = tg.node(way_out.to).is_crossroad() ? city.crossroad_limits(out).stop_setback_m : 0.0;
    const double rear_at_stop_m = way_out.lane_length_m - stop_m - car_length_m;
    if (city.crossroad_limits(route.edges[i - 1]).turn_round_rejoin_m > rear_at_stop_m) {
      return true;
    }
  }
  return false;
}

std::vector<std::uint32_t> parse_node_path(const std::string & text)
{
  const ScenarioError bad("expected TG node ids joined by '-', e.g. 3-4-5");
  std::vector<std::uint32_t> nodes;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = std::min(text.find('-', begin), text.size());
    const std::string part = text.substr(begin, end - begin);
    if (part.empty() || part.size() > 9 ||
        !std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      throw bad;
    }
    nodes.push_back(static_cast<std::uint32_t>(std::stoul(part)));
    if (end == text.size()) {
      return nodes;
    }
    begin = end + 1;
  }
}

std::vector<Trip> make_trips(const map::CityMap & city, const ScenarioParams & params)
{
  const auto & tg = city.tg();
  if (params.vehicles < 0) {
    throw ScenarioError("fleet.vehicles must be >= 0");
  }
  if (tg.num_edges() < 2) {
    throw ScenarioError("map " + city.source() + " has fewer than two lanes");
  }
  if (params.pinned_routes.size() > static_cast<std::size_t>(params.vehicles)) {
    throw ScenarioError("fleet.trips: " + std::to_string(params.pinned_routes.size()) +
                        " pinned trips for " + std::to_string(params.vehicles) +
                        " vehicles (fleet.vehicles)");
  }
  std::vector<map::Route> pinned;
  for (std::size_t i = 0; i < params.pinned_routes.size(); ++i) {
    pinned.push_back(pinned_route(city, params.pinned_routes[i], i));
  }
  Draw draw(params.seed);
  const auto n = static_cast<std::size_t>(params.vehicles);

  // Start lanes: a shuffled cycle over all lanes, so they differ while n <= lanes.
  std::vector<std::uint32_t> lanes(tg.num_edges());
  std::iota(lanes.begin(), lanes.end(), 0u);
  for (std::size_t i = lanes.size(); i > 1; --i) {
    std::swap(lanes[i - 1], lanes[draw.index(i)]);
  }
  // Which vehicles are dynamic obstacles: the first round(n * ratio) of a shuffle.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  for (std::size_t i = order.size(); i > 1; --i) {
    std::swap(order[i - 1], order[draw.index(i)]);
  }
  const auto dynamic = static_cast<std::size_t>(std::lround(params.dynamic_ratio * n));

  std::vector<Trip> trips(n);
  for (std::size_t k = 0; k < dynamic && k < n; ++k) {
    trips[order[k]].dynamic_obstacle = true;
  }
  constexpr int kStartLaneTries = 8;
  std::size_t next_lane = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Trip & trip = trips[i];
    trip.vehicle_id = static_cast<std::uint32_t>(i);
    trip.depart_s = params.first_departure_s + static_cast<double>(i) * params.start_spacing_s;
    trip.v_max_mps = params.v_max_mps;
    if (trip.dynamic_obstacle) {
      const double f = params.dynamic_speed_fraction;
      trip.v_max_mps *= f + (1.0 - f) * draw.unit();
    }
    // Start lanes come from the shuffled cycle. A lane from which every route drawn is longer
    // than max_route_m (a long lane onto a one-way arterial, say), or needs a U-turn, a turn
    // loop or a turn in a short dead end, gives way to the next lane of the cycle, up to
    // kStartLaneTries lanes; the best route of all of them is kept.
    std::optional<DrawnRoute> chosen;
    for (int tries = 0; tries < kStartLaneTries; ++tries) {
      const std::uint32_t start = lanes[next_lane++ % lanes.size()];
      auto drawn = best_route_from(city, params, draw, start);
      if (drawn && (!chosen || drawn->rank > chosen->rank)) {
        chosen = std::move(drawn);
      }
      if (!chosen || (!too_long(params, chosen->route) && chosen->rank > kLastResort / 2.0)) {
        break;  // no route at all is reported below; only a last resort looks further
      }
    }
    if (!chosen) {
      throw ScenarioError("no route starts on lane " +
                          std::to_string(lanes[(next_lane - 1) % lanes.size()]) + " of " +
                          city.source());
    }
    trip.start_edge = chosen->route.edges.front();
    trip.goal_edge = chosen->goal;
    trip.route = std::move(chosen->route);
  }
  // Pins replace the draws only now, so that the vehicles without one keep theirs.
  for (std::size_t i = 0; i < pinned.size(); ++i) {
    trips[i].route = std::move(pinned[i]);
    trips[i].start_edge = trips[i].route.edges.front();
    trips[i].goal_edge = trips[i].route.edges.back();
  }
  return trips;
}

std::vector<std::uint32_t> ownership_groups(const map::CityMap & city)
{
  const auto & tg = city.tg();
  std::vector<std::uint32_t> group(tg.num_nodes());
  std::iota(group.begin(), group.end(), 0u);
  // Union-find with the smaller id as root, so that a group's root is its smallest id.
  const auto root = [&](std::uint32_t n) {
    while (group[n] != n) {
      group[n] = group[group[n]];
      n = group[n];
    }
    return n;
  };
  for (const auto & e : tg.edges()) {
    if (e.lane_length_m < kJointOwnershipLaneM && tg.node(e.from).is_crossroad() &&
        tg.node(e.to).is_crossroad()) {
      const auto a = root(e.from);
      const auto b = root(e.to);
      group[std::max(a, b)] = std::min(a, b);
    }
  }
  for (std::uint32_t n = 0; n < group.size(); ++n) {
    group[n] = root(n);
  }
  return group;
}

namespace
{

std::uint32_t owner_of_group(std::uint32_t group, int owners)
{
  return owners <= 1 ? 0u : group % static_cast<std::uint32_t>(owners);
}

}  // namespace

std::uint32_t crossroad_owner(const map::CityMap & city, std::uint32_t crossroad, int owners)
{
  return owner_of_group(ownership_groups(city).at(crossroad), owners);
}

std::vector<std::uint32_t> owned_crossroads(const map::CityMap & city, std::uint32_t owner,
                                            int owners)
{
  const auto groups = ownership_groups(city);
  std::vector<std::uint32_t> out;
  for (std::uint32_t n = 0; n < city.tg().num_nodes(); ++n) {
    if (city.tg().node(n).is_crossroad() && owner_of_group(groups[n], owners) == owner) {
      out.push_back(n);
    }
  }
  return out;
}

}  // namespace coopnav::scenario
