#include <cstdlib>
#include <sstream>
#include <string>

#include "coopnav/map/city_map.hpp"
#include "map__osm_reader.hpp"

namespace coopnav::map
{
namespace
{

// Generated maps are placed at Grenoble centre, the study's city, so GeoJSON exports land
// somewhere sensible.
constexpr double kGridOriginLatDeg = 45.1885;
constexpr double kGridOriginLonDeg = 5.7245;

std::string grid_spec(const GridParams & p)
{
  std::ostringstream out;
  out << "grid:" << p.rows << "x" << p.cols;
  if (p.block_m != GridParams{}.block_m) {
    out << ":" << p.block_m;
  }
  return out.str();
}

GridParams parse_grid_spec(const std::string & spec)
{
  const std::string body = spec.substr(5);
  auto fail = [&](const std::string & why) {
    return MapError(spec + ": bad grid spec (" + why + "); expected grid:RxC or grid:RxC:block_m");
  };
  GridParams p;
  const char * s = body.c_str();
  char * end = nullptr;
  const long rows = std::strtol(s, &end, 10);
  if (end == s || *end != 'x') {
    throw fail("no RxC");
  }
  s = end + 1;
  const long cols = std::strtol(s, &end, 10);
  if (end == s || (*end != '\0' && *end != ':')) {
    throw fail("no column count");
  }
  if (*end == ':') {
    s = end + 1;
    const double block = std::strtod(s, &end);
    if (end == s || *end != '\0') {
      throw fail("bad block length");
    }
    p.block_m = block;
  }
  if (rows < 1 || cols < 1 || rows > 1000 || cols > 1000) {
    throw fail("rows and columns must be in 1..1000");
  }
  p.rows = static_cast<int>(rows);
  p.cols = static_cast<int>(cols);
  return p;
}

}  // namespace

CityMap make_grid_city(const GridParams & p, const StopLineParams & stop_lines)
{
  const std::string source = grid_spec(p);
  if (p.rows < 1 || p.cols < 1 || p.rows * p.cols < 2) {
    throw MapError(source + ": a grid needs at least 2 crossroads");
  }
  if (!(p.block_m >= 1.0) || p.lanes_per_direction < 1 || !(p.lane_width_m > 0.0)) {
    throw MapError(source + ": block_m >= 1, lanes_per_direction >= 1, lane_width_m > 0 required");
  }
  StreetNetwork net;
  auto id = [&](int r, int c) { return static_cast<std::uint32_t>(r * p.cols + c); };
  for (int r = 0; r < p.rows; ++r) {
    for (int c = 0; c < p.cols; ++c) {
      net.nodes.push_back({core::Vec2(c * p.block_m, r * p.block_m), 0});
    }
  }
  auto add = [&](std::uint32_t a, std::uint32_t b) {
    StreetSpec st;
    st.from = a;
    st.to = b;
    st.centreline = {net.nodes[a].position, net.nodes[b].position};
    st.forward_lanes = st.backward_lanes = p.lanes_per_direction;
    st.lane_width_m = p.lane_width_m;
    net.streets.push_back(st);
  };
  for (int r = 0; r < p.rows; ++r) {
    for (int c = 0; c + 1 < p.cols; ++c) {
      add(id(r, c), id(r, c + 1));
    }
  }
  for (int r = 0; r + 1 < p.rows; ++r) {
    for (int c = 0; c < p.cols; ++c) {
      add(id(r, c), id(r + 1, c));
    }
  }
  LoadReport report;
  return build_city(net, source, LocalProjection(kGridOriginLatDeg, kGridOriginLonDeg), report,
                    stop_lines);
}

CityMap load_city(const std::string & spec, const StopLineParams & stop_lines)
{
  if (spec.rfind("grid:", 0) == 0) {
    CityMap city = make_grid_city(parse_grid_spec(spec), stop_lines);
    return city;
  }
  if (spec.empty()) {
    throw MapError("(empty map spec): expected a file path or grid:RxC");
  }
  LoadReport report;
  LocalProjection projection;
  const StreetNetwork net = detail::read_osm(spec, report, projection);
  return build_city(net, spec, projection, std::move(report), stop_lines);
}

}  // namespace coopnav::map
