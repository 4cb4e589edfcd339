#include "coopnav/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "coopnav/routing/routing.hpp"

namespace coopnav::scenario
{
namespace
{

// std::uniform_*_distribution differ between standard libraries; every process of a fleet
// must draw the same trips, so the mapping from the engine's bits is written out here.
class Draw
{
public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(engine_() % n); }
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

private:
  std::mt19937_64 engine_;
};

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

}  // namespace

std::vector<Trip> make_trips(const map::CityMap & city, const ScenarioParams & params)
{
  const auto & tg = city.tg();
  if (params.vehicles < 0) {
    throw ScenarioError("fleet.vehicles must be >= 0");
  }
  if (tg.num_edges() < 2) {
    throw ScenarioError("map " + city.source() + " has fewer than two lanes");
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
  constexpr int kAttempts = 200;
  for (std::size_t i = 0; i < n; ++i) {
    Trip & trip = trips[i];
    trip.vehicle_id = static_cast<std::uint32_t>(i);
    trip.start_edge = lanes[i % lanes.size()];
    trip.depart_s = params.first_departure_s + static_cast<double>(i) * params.start_spacing_s;
    trip.v_max_mps = params.v_max_mps;
    if (trip.dynamic_obstacle) {
      const double f = params.dynamic_speed_fraction;
      trip.v_max_mps *= f + (1.0 - f) * draw.unit();
    }
    const auto & first = tg.edge(trip.start_edge);
    // Preference: a route in [min_route_m, max_route_m]; else the longest one below the
    // minimum; else (everything is too long) the shortest one found; a route with a U-turn at
    // a crossroad only if nothing else starts here.
    std::optional<map::Route> best;
    std::uint32_t best_goal = map::kInvalidId;
    auto rank = [&](const map::Route & r) {
      if (has_u_turn(tg, r)) {
        return -1e13 - r.cost_m;  // last resort: some lanes only lead on through a U-turn
      }
      const bool too_long = params.max_route_m > 0.0 && r.cost_m > params.max_route_m;
      if (too_long) {
        return -r.cost_m;  // below every acceptable route, shorter is better
      }
      return r.cost_m >= params.min_route_m ? 1e12 : r.cost_m;
    };
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      const auto goal = static_cast<std::uint32_t>(draw.index(tg.num_edges()));
      const auto & last = tg.edge(goal);
      if (goal == trip.start_edge || last.street == first.street) {
        continue;
      }
      auto middle = routing::astar(tg, first.to, last.from);
      if (!middle) {
        continue;
      }
      map::Route route;
      route.nodes.push_back(first.from);
      route.edges.push_back(trip.start_edge);
      route.nodes.insert(route.nodes.end(), middle->nodes.begin(), middle->nodes.end());
      route.edges.insert(route.edges.end(), middle->edges.begin(), middle->edges.end());
      route.edges.push_back(goal);
      route.nodes.push_back(last.to);
      route.cost_m = first.length_m + middle->cost_m + last.length_m;
      if (!best || rank(route) > rank(*best)) {
        best = route;
        best_goal = goal;
      }
      if (rank(*best) >= 1e12) {
        break;
      }
    }
    if (!best) {
      throw ScenarioError("no route starts on lane " +
                          std::to_string(trip.start_edge) + " of " + city.source());
    }
    trip.goal_edge = best_goal;
    trip.route = std::move(*best);
  }
  return trips;
}

std::uint32_t crossroad_owner(std::uint32_t crossroad, int owners)
{
  return owners <= 1 ? 0u : crossroad % static_cast<std::uint32_t>(owners);
}

std::vector<std::uint32_t> owned_crossroads(const map::CityMap & city, std::uint32_t owner,
                                            int owners)
{
  std::vector<std::uint32_t> out;
  for (std::uint32_t n = 0; n < city.tg().num_nodes(); ++n) {
    if (city.tg().node(n).is_crossroad() && crossroad_owner(n, owners) == owner) {
      out.push_back(n);
    }
  }
  return out;
}

}  // namespace coopnav::scenario
