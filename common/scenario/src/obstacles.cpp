#include "coopnav/scenario/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <set>
#include <string>

#include "coopnav/core/angles.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "draw.hpp"

namespace coopnav::scenario
{
namespace
{

// The lane's centre line: its GG nodes in travel order.
std::vector<core::Vec2> lane_polyline(const map::CityMap & city, const map::TgEdge & lane)
{
  std::vector<core::Vec2> out;
  out.reserve(lane.gg_nodes.size());
  for (const auto n : lane.gg_nodes) {
    out.push_back(city.gg().node(n).position);
  }
  return out;
}

double polyline_length(const std::vector<core::Vec2> & pts)
{
  double len = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    len += (pts[i] - pts[i - 1]).norm();
  }
  return len;
}

// Point and heading at arc length s along the polyline (clamped to its ends).
std::pair<core::Vec2, double> polyline_pose(const std::vector<core::Vec2> & pts, double s_m)
{
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const core::Vec2 d = pts[i] - pts[i - 1];
    const double len = d.norm();
    if (len < 1e-9) {
      continue;
    }
    if (s_m <= len || i + 1 == pts.size()) {
      const double t = std::clamp(s_m / len, 0.0, 1.0);
      return {pts[i - 1] + t * d, std::atan2(d.y(), d.x())};
    }
    s_m -= len;
  }
  return {pts.empty() ? core::Vec2::Zero() : pts.front(), 0.0};
}

// The largest turn of the polyline's heading between arc lengths from_m and to_m, against its
// heading at from_m [rad].
double bend_between(const std::vector<core::Vec2> & pts, double from_m, double to_m)
{
  const double start = polyline_pose(pts, from_m).second;
  double bend = 0.0;
  for (double s = from_m; s <= to_m + 1e-9; s += 1.0) {
    bend = std::max(bend, std::abs(core::angle_diff(polyline_pose(pts, std::min(s, to_m)).second, start)));
  }
  return bend;
}

// True if `to` is reachable from `from` over lanes that are not closed (breadth first).
bool reachable(const map::TopologicalGraph & tg, std::uint32_t from, std::uint32_t to,
               const std::set<std::uint32_t> & closed)
{
  std::vector<char> seen(tg.num_nodes(), 0);
  std::vector<std::uint32_t> frontier{from};
  seen[from] = 1;
  while (!frontier.empty()) {
    const std::uint32_t n = frontier.back();
    frontier.pop_back();
    if (n == to) {
      return true;
    }
    for (const auto e : tg.node(n).out_edges) {
      const auto next = tg.edge(e).to;
      if (closed.count(e) == 0 && !seen[next]) {
        seen[next] = 1;
        frontier.push_back(next);
      }
    }
  }
  return false;
}

// Lane ids in a seeded order (Fisher-Yates with Draw, which is the same on every standard
// library).
std::vector<std::uint32_t> shuffled_lanes(const map::TopologicalGraph & tg, Draw & draw)
{
  std::vector<std::uint32_t> lanes(tg.num_edges());
  std::iota(lanes.begin(), lanes.end(), 0U);
  for (std::size_t i = lanes.size(); i > 1; --i) {
    std::swap(lanes[i - 1], lanes[draw.index(i)]);
  }
  return lanes;
}

// The barrier that closes lane e at its mouth, or nothing if some car coming to its crossroad
// could not see it from where it decides (params.closure_sight_m).
std::optional<StaticObstacle> closure_of(const map::CityMap & city, std::uint32_t e,
                                         const ObstacleParams & params)
{
  const auto & tg = city.tg();
  const map::TgEdge & lane = tg.edge(e);
  const auto pts = lane_polyline(city, lane);
  const double s = city.crossroad_limits(e).clear_advance_m + params.closure_inset_m +
                   0.5 * params.closure_depth_m;
  if (s + 0.5 * params.closure_depth_m >= polyline_length(pts)) {
    return std::nullopt;
  }
  const auto [p, heading] = polyline_pose(pts, s);
  // From each in-lane's end: the region entry, from which a car's laws place its stop point
  // and so its deciding point (the geometric stop line is set back from it, or at it).
  for (const auto in : tg.node(lane.from).in_edges) {
    const auto in_pts = lane_polyline(city, tg.edge(in));
    if ((in_pts.back() - p).norm() > params.closure_sight_m) {
      return std::nullopt;
    }
  }
  StaticObstacle o;
  o.tg_edge = e;
  o.lane_s_m = s;
  o.centre = p;
  o.heading_rad = heading;
  o.length_m = params.closure_depth_m;
  // The whole lane, less a little, so that a car in the opposite lane passes it with room.
  o.width_m = lane.width_m - 0.3;
  o.closure = true;
  return o;
}

}  // namespace

std::vector<StaticObstacle> place_obstacles(const map::CityMap & city, const ObstacleParams & params,
                                            const std::vector<Trip> & trips)
{
  std::vector<StaticObstacle> out;
  if (params.count <= 0 && params.closures <= 0) {
    return out;
  }
  const auto & tg = city.tg();
  Draw draw(params.seed ^ 0x0b57ac1e5eedULL);
  const std::vector<std::uint32_t> lanes = shuffled_lanes(tg, draw);
  std::set<std::uint32_t> streets_used;
  for (const auto e : lanes) {
    if (static_cast<int>(out.size()) == params.count) {
      break;
    }
    const map::TgEdge & lane = tg.edge(e);
    if (!lane.has_reverse_lane() || streets_used.count(lane.street) != 0) {
      continue;
    }
    const auto pts = lane_polyline(city, lane);
    const double len = polyline_length(pts);
    const auto & limits = city.crossroad_limits(e);
    const double lo = limits.clear_advance_m + params.clear_of_crossroads_m + 0.5 * params.length_m;
    const double hi =
      len - limits.stop_setback_m - params.clear_of_crossroads_m - 0.5 * params.length_m;
    if (hi < lo) {
      continue;
    }
    // A few draws along the lane for a straight stretch (on a straight lane the first holds).
    constexpr int kDraws = 8;
    double s = 0.0;
    bool straight = false;
    for (int k = 0; k < kDraws && !straight; ++k) {
      s = lo + draw.unit() * (hi - lo);
      straight = bend_between(pts, s - params.straight_before_m, s + params.straight_after_m) <=
                 params.max_bend_rad;
    }
    if (!straight) {
      continue;
    }
    const auto [p, heading] = polyline_pose(pts, s);
    const core::Vec2 right{std::sin(heading), -std::cos(heading)};
    StaticObstacle o;
    o.id = static_cast<std::uint32_t>(out.size());
    o.tg_edge = e;
    o.lane_s_m = s;
    o.centre = p + params.lateral_offset_m * right;
    o.heading_rad = heading;
    o.length_m = params.length_m;
    o.width_m = params.width_m;
    out.push_back(o);
    streets_used.insert(lane.street);
  }
  if (static_cast<int>(out.size()) < params.count) {
    throw ScenarioError("obstacles.count: " + std::to_string(params.count) +
                        " static obstacles asked for, but only " + std::to_string(out.size()) +
                        " two-way streets of this map have a lane long enough (" +
                        std::to_string(2.0 * params.clear_of_crossroads_m + params.length_m) +
                        " m between its crossroad limits) and straight where the car would stand");
  }
  // Closures, on their own draw so that adding some keeps the parked cars where they were.
  Draw closure_draw(params.seed ^ 0xc105ed1a9e5ULL);
  std::set<std::uint32_t> trip_lanes;
  for (const auto & t : trips) {
    trip_lanes.insert(t.route.edges.front());
    trip_lanes.insert(t.route.edges.back());
  }
  std::set<std::uint32_t> closed;
  int closures = 0;
  for (const auto e : shuffled_lanes(tg, closure_draw)) {
    if (closures == params.closures) {
      break;
    }
    const map::TgEdge & lane = tg.edge(e);
    if (streets_used.count(lane.street) != 0 || trip_lanes.count(e) != 0 ||
        !tg.node(lane.from).is_crossroad()) {
      continue;
    }
    // No parked car on a lane into its crossroad: a car dodging one there tests only its
    // escape against the grid, and could reach the crossroad before it sees the barrier.
    const auto & ins = tg.node(lane.from).in_edges;
    if (std::any_of(out.begin(), out.end(), [&](const StaticObstacle & o) {
          return std::find(ins.begin(), ins.end(), o.tg_edge) != ins.end();
        })) {
      continue;
    }
    auto barrier = closure_of(city, e, params);
    if (!barrier) {
      continue;
    }
    // A way around every closed lane, this one included, with all of them closed.
    closed.insert(e);
    const bool around = std::all_of(closed.begin(), closed.end(), [&](std::uint32_t c) {
      return reachable(tg, tg.edge(c).from, tg.edge(c).to, closed);
    });
    if (!around) {
      closed.erase(e);
      continue;
    }
    barrier->id = static_cast<std::uint32_t>(out.size());
    out.push_back(*barrier);
    streets_used.insert(lane.street);
    ++closures;
  }
  if (closures < params.closures) {
    throw ScenarioError("obstacles.closures: " + std::to_string(params.closures) +
                        " closed lanes asked for, but only " + std::to_string(closures) +
                        " lanes of this map can be closed (a street without a parked car, no trip "
                        "starting or ending on it, a way around it, and its barrier within " +
                        std::to_string(static_cast<int>(params.closure_sight_m)) +
                        " m of every stop line of its crossroad: see sensor.range_m)");
  }
  return out;
}

}  // namespace coopnav::scenario
