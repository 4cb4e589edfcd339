#include "coopnav/tiji/itinerary_corridor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "coopnav/map/driven_line.hpp"

namespace coopnav::tiji
{
namespace
{

using Points = std::vector<core::Vec2>;

std::vector<map::PassSpan> passes_of(const map::Itinerary & it)
{
  std::vector<map::PassSpan> out;
  for (const auto & pass : it.crossroads()) {
    out.push_back({pass.entry_s_m, pass.exit_s_m});
  }
  return out;
}

// Full extra width over the pass and its aprons, tapering to none (a kerb does not step).
std::vector<double> widths_along(const Points & pts, const map::Itinerary & it, double s_from,
                                 const CorridorOptions & o)
{
  const std::vector<map::PassSpan> passes = passes_of(it);
  std::vector<double> out;
  out.reserve(pts.size());
  for (const auto & q : map::project_forward(pts, it.points(), it.arc_lengths(), s_from)) {
    out.push_back(it.lane_width_m(q.s_m) + o.crossroad_extra_width_m *
                                             map::crossroad_weight(passes, q.s_m, o.crossroad_apron_m));
  }
  return out;
}

}  // namespace

Corridor corridor_from_itinerary(const map::Itinerary & itinerary, double s_from_m, double s_to_m,
                                 const CorridorOptions & options)
{
  s_to_m = std::min(s_to_m, itinerary.length_m());
  s_from_m = std::max(s_from_m, 0.0);
  if (itinerary.points().size() < 2 || !(s_to_m - s_from_m > 1e-3)) {
    throw std::invalid_argument("corridor_from_itinerary: empty stretch [" +
                                std::to_string(s_from_m) + ", " + std::to_string(s_to_m) + "]");
  }
  // The itinerary's polygon restricted to [s_from, s_to], ends interpolated, duplicates dropped.
  Points raw{itinerary.position(s_from_m)};
  std::vector<double> raw_s{s_from_m};
  auto push = [&](const core::Vec2 & q, double s_q) {
    if ((q - raw.back()).norm() >= 1e-3) {
      raw.push_back(q);
      raw_s.push_back(s_q);
    }
  };
  const auto & s = itinerary.arc_lengths();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] > s_from_m && s[i] < s_to_m) {
      push(itinerary.points()[i], s[i]);
    }
  }
  push(itinerary.position(s_to_m), s_to_m);
  Points pts = map::driven_line(raw, raw_s, passes_of(itinerary), options);
  std::vector<double> widths = widths_along(pts, itinerary, s_from_m, options);
  return Corridor(std::move(pts), std::move(widths));
}

}  // namespace coopnav::tiji
