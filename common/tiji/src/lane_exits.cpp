#include "coopnav/tiji/lane_exits.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace coopnav::tiji
{
namespace
{

// The lane as a corridor of the itinerary's own polyline and widths, for its signed
// projection.
Corridor lane_of(const map::Itinerary & itinerary)
{
  std::vector<double> widths;
  widths.reserve(itinerary.points().size());
  for (const double s : itinerary.arc_lengths()) {
    widths.push_back(itinerary.lane_width_m(s));
  }
  return Corridor(itinerary.points(), std::move(widths));
}

// A body corner is at most a car length from the rear axle, and a loop's points map within
// a loop's size of its corner: the lane is searched this far around the axle's arc length [m].
constexpr double kSearchM = 15.0;

}  // namespace

std::vector<double> itinerary_s_along(const Corridor & corridor, const map::Itinerary & itinerary,
                                      double step_m)
{
  const auto m = static_cast<std::size_t>(corridor.length_m() / step_m) + 2;
  std::vector<double> out;
  out.reserve(m);
  double hint = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    const double cs = std::min(static_cast<double>(j) * step_m, corridor.length_m());
    hint = std::max(hint, itinerary.project(corridor.position(cs), hint - 1.0, hint + 25.0));
    out.push_back(hint);
  }
  return out;
}

std::vector<LaneExit> lane_exits(const Corridor & corridor, const map::Itinerary & itinerary,
                                 const std::vector<double> & itinerary_s, double step_m,
                                 const kinematics::Footprint & body, double tracking_allowance_m)
{
  std::vector<LaneExit> out;
  if (itinerary.points().size() < 2) {
    return out;
  }
  const Corridor lane = lane_of(itinerary);
  for (std::size_t j = 0; j < itinerary_s.size(); ++j) {
    const double cs = std::min(static_cast<double>(j) * step_m, corridor.length_m());
    const core::Vec2 p = corridor.position(cs);
    const double s = itinerary_s[j];
    double depth = -1e9;
    bool out_of_lane = false;
    for (const core::Vec2 & c : body.corners(p.x(), p.y(), corridor.heading_rad(cs))) {
      const Corridor::Projection q = lane.project(c, s - kSearchM, s + kSearchM);
      const double width = lane.lane_width_m(q.s_m);
      const double beyond = std::abs(q.lateral_m) - 0.5 * width;
      depth = std::max(depth, beyond);
      out_of_lane = out_of_lane ||
                    beyond > std::max(0.0, 0.5 * (width - body.width_m) - tracking_allowance_m);
    }
    if (!out_of_lane) {
      continue;
    }
    if (!out.empty() && cs - out.back().cs_end_m <= 2.0 * step_m + 1e-9) {
      out.back().cs_end_m = cs;
      out.back().depth_m = std::max(out.back().depth_m, depth);
    } else {
      out.push_back({cs, cs, depth});
    }
  }
  return out;
}

std::vector<kinematics::PlacedFootprint> bodies_along(const Corridor & corridor, const LaneExit & exit,
                                                      const kinematics::Footprint & body, double step_m)
{
  std::vector<kinematics::PlacedFootprint> out;
  const double to = std::min(corridor.length_m(), exit.cs_end_m + 0.5);
  for (double cs = std::max(0.0, exit.cs_begin_m - 1.0); cs <= to + 1e-9; cs += step_m) {
    const core::Vec2 p = corridor.position(cs);
    out.push_back({body, p.x(), p.y(), corridor.heading_rad(cs)});
  }
  return out;
}

}  // namespace coopnav::tiji
