#include "coopnav/scenario/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <string>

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

}  // namespace

std::vector<StaticObstacle> place_obstacles(const map::CityMap & city, const ObstacleParams & params)
{
  std::vector<StaticObstacle> out;
  if (params.count <= 0) {
    return out;
  }
  const auto & tg = city.tg();
  // Candidate lanes in id order, then shuffled by the seed (Fisher-Yates with Draw, which is
  // the same on every standard library).
  std::vector<std::uint32_t> lanes(tg.num_edges());
  std::iota(lanes.begin(), lanes.end(), 0U);
  Draw draw(params.seed ^ 0x0b57ac1e5eedULL);
  for (std::size_t i = lanes.size(); i > 1; --i) {
    std::swap(lanes[i - 1], lanes[draw.index(i)]);
  }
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
    const double s = lo + draw.unit() * (hi - lo);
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
                        " m between its crossroad limits)");
  }
  return out;
}

}  // namespace coopnav::scenario
