// OSM import with libosmium: which ways are car-drivable, how many lanes they carry in each
// direction, and how they join into streets between crossroads (thesis §5.1).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <unordered_map>
#include <vector>

#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/flex_mem.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/visitor.hpp>

#include "map__osm_reader.hpp"

namespace coopnav::map::detail
{
namespace
{

/// Defaults of a drivable highway class when the way has no lanes/width tags.
struct ClassDefaults
{
  const char * highway;
  int lanes_per_direction;  // when neither lanes nor lanes:forward/backward is tagged
  double lane_width_m;      // when width is not tagged
  bool implied_oneway;      // motorways and their links are one-way unless tagged otherwise
};

// Car-drivable classes. Tracks, paths and unknown "road" are left out on purpose.
constexpr ClassDefaults kClasses[] = {
  {"motorway", 2, 3.75, true},     {"motorway_link", 1, 3.5, true},
  {"trunk", 1, 3.5, false},        {"trunk_link", 1, 3.5, false},
  {"primary", 1, 3.5, false},      {"primary_link", 1, 3.5, false},
  {"secondary", 1, 3.25, false},   {"secondary_link", 1, 3.25, false},
  {"tertiary", 1, 3.0, false},     {"tertiary_link", 1, 3.0, false},
  {"unclassified", 1, 3.0, false}, {"residential", 1, 3.0, false},
  {"living_street", 1, 2.75, false}, {"service", 1, 2.75, false},
};

const ClassDefaults * drivable_class(const char * highway)
{
  if (highway == nullptr) {
    return nullptr;
  }
  for (const auto & c : kClasses) {
    if (std::strcmp(c.highway, highway) == 0) {
      return &c;
    }
  }
  return nullptr;
}

bool is_one_of(const char * v, std::initializer_list<const char *> options)
{
  if (v == nullptr) {
    return false;
  }
  for (const char * o : options) {
    if (std::strcmp(v, o) == 0) {
      return true;
    }
  }
  return false;
}

/// Leading integer of a tag ("2", "2;3"), or -1.
int parse_count(const char * v)
{
  if (v == nullptr) {
    return -1;
  }
  char * end = nullptr;
  const long n = std::strtol(v, &end, 10);
  return (end != v && n > 0 && n < 16) ? static_cast<int>(n) : -1;
}

/// Width tag in metres ("7", "7.5 m", "24'" or "24 ft" converted), or -1.
double parse_width_m(const char * v)
{
  if (v == nullptr) {
    return -1.0;
  }
  char * end = nullptr;
  double w = std::strtod(v, &end);
  if (end == v || !(w > 0.0)) {
    return -1.0;
  }
  while (*end == ' ') {
    ++end;
  }
  if (*end == '\'' || std::strncmp(end, "ft", 2) == 0) {
    w *= 0.3048;
  }
  return w;
}

struct WayPiece
{
  std::int64_t way_id;
  std::string highway;
  int forward_lanes;   // along the way's node order
  int backward_lanes;
  double lane_width_m;
  std::vector<std::int64_t> refs;
  std::vector<osmium::Location> locations;
};

class DrivableWays : public osmium::handler::Handler
{
public:
  explicit DrivableWays(LoadReport & report) : report_(report) {}

  void node(const osmium::Node &) { ++report_.osm_nodes; }

  void way(const osmium::Way & way)
  {
    ++report_.osm_ways;
    const osmium::TagList & tags = way.tags();
    const ClassDefaults * cls = drivable_class(tags["highway"]);
    if (cls == nullptr || is_one_of(tags["area"], {"yes"}) ||
        is_one_of(tags["service"], {"parking_aisle", "drive-through", "emergency_access"})) {
      return;
    }
    const char * motor = tags["motor_vehicle"] ? tags["motor_vehicle"] : tags["motorcar"];
    if (is_one_of(motor, {"no", "private"}) ||
        (motor == nullptr && is_one_of(tags["access"], {"no", "private"}))) {
      return;
    }
    ++report_.drivable_ways;

    // Direction: oneway=yes/-1, implied by roundabouts and motorways.
    const char * oneway = tags["oneway"];
    int direction = 0;  // 0 two-way, +1 forward only, -1 backward only
    if (is_one_of(oneway, {"yes", "true", "1"})) {
      direction = 1;
    } else if (is_one_of(oneway, {"-1", "reverse"})) {
      direction = -1;
    } else if (is_one_of(oneway, {"reversible", "alternating"})) {
      ++report_.skipped_ways;  // direction changes over time: not a fixed lane graph
      return;
    } else if (oneway == nullptr &&
               (cls->implied_oneway || is_one_of(tags["junction"], {"roundabout", "circular"}))) {
      direction = 1;
    }

    // Lanes: lanes:forward/backward, else lanes split between the directions, else defaults.
    const int total_tag = parse_count(tags["lanes"]);
    int fwd = 0;
    int bwd = 0;
    if (direction != 0) {
      const int n = total_tag > 0 ? total_tag : cls->lanes_per_direction;
      (direction > 0 ? fwd : bwd) = n;
    } else {
      fwd = parse_count(tags["lanes:forward"]);
      bwd = parse_count(tags["lanes:backward"]);
      if (fwd < 0 || bwd < 0) {
        if (total_tag >= 2) {
          fwd = fwd > 0 ? fwd : (bwd > 0 ? std::max(1, total_tag - bwd) : total_tag / 2);
          bwd = bwd > 0 ? bwd : std::max(1, total_tag - fwd);
        } else {
          fwd = fwd > 0 ? fwd : cls->lanes_per_direction;
          bwd = bwd > 0 ? bwd : cls->lanes_per_direction;
        }
      }
    }
    double lane_width = cls->lane_width_m;
    const double width = parse_width_m(tags["width"]);
    if (width > 0.0) {
      lane_width = std::clamp(width / (fwd + bwd), 2.25, 5.0);
    }

    // Split at node refs without a location (extract borders) into located runs.
    WayPiece piece{way.id(), tags["highway"], fwd, bwd, lane_width, {}, {}};
    bool any = false;
    auto flush = [&]() {
      if (piece.refs.size() >= 2) {
        pieces.push_back(piece);
        any = true;
      }
      piece.refs.clear();
      piece.locations.clear();
    };
    for (const osmium::NodeRef & nr : way.nodes()) {
      if (!nr.location().valid()) {
        ++report_.missing_node_refs;
        flush();
        continue;
      }
      if (!piece.refs.empty() && piece.refs.back() == nr.ref()) {
        continue;  // repeated node: no zero-length piece
      }
      piece.refs.push_back(nr.ref());
      piece.locations.push_back(nr.location());
    }
    flush();
    if (!any) {
      ++report_.skipped_ways;
    }
  }

  std::vector<WayPiece> pieces;

private:
  LoadReport & report_;
};

struct Segment
{
  std::uint32_t a;
  std::uint32_t b;
  std::uint32_t piece;
};

struct Layout
{
  int fwd;
  int bwd;
  double width;
  bool operator==(const Layout & o) const
  {
    return fwd == o.fwd && bwd == o.bwd && width == o.width;
  }
};

}  // namespace

StreetNetwork read_osm(const std::string & path, LoadReport & report, LocalProjection & projection)
{
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw MapError(path + ": file not found");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw MapError(path + ": is a directory, not an OSM file");
  }
  if (std::filesystem::file_size(path, ec) == 0) {
    throw MapError(path + ": file is empty");
  }

  DrivableWays ways(report);
  try {
    using Index = osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;
    Index index;
    osmium::handler::NodeLocationsForWays<Index> locations(index);
    locations.ignore_errors();  // ways crossing the extract border: handled as missing refs
    osmium::io::Reader reader(path, osmium::osm_entity_bits::node | osmium::osm_entity_bits::way);
    osmium::apply(reader, locations, ways);
    reader.close();
  } catch (const std::exception & e) {
    throw MapError(path + ": cannot read OSM data: " + e.what());
  }
  if (report.osm_nodes == 0 && report.osm_ways == 0) {
    throw MapError(path + ": no OSM nodes or ways in the file (not OSM data?)");
  }
  if (ways.pieces.empty()) {
    throw MapError(path + ": no car-drivable roads (highway=motorway...service) in " +
                   std::to_string(report.osm_ways) + " ways");
  }

  // Dense node indices in order of first appearance, and a local frame at the bbox centre.
  std::unordered_map<std::int64_t, std::uint32_t> index_of;
  std::vector<std::int64_t> osm_id;
  std::vector<osmium::Location> loc;
  double min_lat = 90.0, max_lat = -90.0, min_lon = 180.0, max_lon = -180.0;
  std::vector<Segment> segments;
  for (std::uint32_t p = 0; p < ways.pieces.size(); ++p) {
    const WayPiece & wp = ways.pieces[p];
    std::uint32_t prev = kInvalidId;
    for (std::size_t k = 0; k < wp.refs.size(); ++k) {
      auto [it, inserted] = index_of.emplace(wp.refs[k], static_cast<std::uint32_t>(osm_id.size()));
      if (inserted) {
        osm_id.push_back(wp.refs[k]);
        loc.push_back(wp.locations[k]);
        min_lat = std::min(min_lat, wp.locations[k].lat());
        max_lat = std::max(max_lat, wp.locations[k].lat());
        min_lon = std::min(min_lon, wp.locations[k].lon());
        max_lon = std::max(max_lon, wp.locations[k].lon());
      }
      if (prev != kInvalidId && prev != it->second) {
        segments.push_back({prev, it->second, p});
      }
      prev = it->second;
    }
  }
  projection = LocalProjection(0.5 * (min_lat + max_lat), 0.5 * (min_lon + max_lon));
  const std::size_t n = osm_id.size();
  std::vector<core::Vec2> pos(n);
  for (std::size_t i = 0; i < n; ++i) {
    pos[i] = projection.to_local(loc[i].lat(), loc[i].lon());
  }

  // Crossroads and dead ends: degree != 2, or a degree-2 node where the lane layout changes.
  struct Incidence
  {
    std::uint32_t segment;
    bool at_b;  // the node is the segment's b end
  };
  std::vector<std::vector<Incidence>> incident(n);
  for (std::uint32_t s = 0; s < segments.size(); ++s) {
    incident[segments[s].a].push_back({s, false});
    incident[segments[s].b].push_back({s, true});
  }
  // Layout of segment s driven away from one of its ends.
  auto layout_leaving = [&](std::uint32_t s, bool from_b) {
    const WayPiece & wp = ways.pieces[segments[s].piece];
    return from_b ? Layout{wp.backward_lanes, wp.forward_lanes, wp.lane_width_m}
                  : Layout{wp.forward_lanes, wp.backward_lanes, wp.lane_width_m};
  };
  std::vector<char> is_tg(n, 0);
  for (std::uint32_t v = 0; v < n; ++v) {
    if (incident[v].size() != 2) {
      is_tg[v] = 1;
      continue;
    }
    const Incidence & in = incident[v][0];
    const Incidence & out = incident[v][1];
    // Arriving along `in` means leaving v along it reversed: flip forward/backward.
    const Layout arrive = layout_leaving(in.segment, in.at_b);
    const Layout leave = layout_leaving(out.segment, out.at_b);
    is_tg[v] = !(Layout{arrive.bwd, arrive.fwd, arrive.width} == leave);
  }

  // Walk chains of degree-2 nodes between TG nodes.
  struct RawStreet
  {
    std::uint32_t from;
    std::uint32_t to;
    std::vector<std::uint32_t> nodes;
    std::uint32_t first_segment;
    bool first_from_b;
  };
  std::vector<RawStreet> raw;
  std::vector<char> visited(segments.size(), 0);
  auto walk = [&](std::uint32_t start, Incidence first) {
    RawStreet st{start, start, {start}, first.segment, first.at_b};
    std::uint32_t cur = start;
    Incidence inc = first;
    while (true) {
      visited[inc.segment] = 1;
      const Segment & sg = segments[inc.segment];
      const std::uint32_t next = inc.at_b ? sg.a : sg.b;
      st.nodes.push_back(next);
      if (is_tg[next]) {
        st.to = next;
        break;
      }
      const auto & two = incident[next];
      const Incidence & other = two[0].segment == inc.segment ? two[1] : two[0];
      inc = other;
      cur = next;
    }
    (void)cur;
    raw.push_back(std::move(st));
  };
  for (std::uint32_t v = 0; v < n; ++v) {
    if (!is_tg[v]) {
      continue;
    }
    for (const Incidence & inc : incident[v]) {
      if (!visited[inc.segment]) {
        walk(v, inc);
      }
    }
  }
  for (std::uint32_t s = 0; s < segments.size(); ++s) {
    if (!visited[s]) {  // a closed ring of degree-2 nodes: cut it at one of them
      is_tg[segments[s].a] = 1;
      walk(segments[s].a, {s, false});
    }
  }

  StreetNetwork net;
  std::vector<std::uint32_t> tg_index(n, kInvalidId);
  for (std::uint32_t v = 0; v < n; ++v) {
    if (is_tg[v]) {
      tg_index[v] = static_cast<std::uint32_t>(net.nodes.size());
      net.nodes.push_back({pos[v], osm_id[v]});
    }
  }
  for (const RawStreet & st : raw) {
    const WayPiece & wp = ways.pieces[segments[st.first_segment].piece];
    const Layout l = layout_leaving(st.first_segment, st.first_from_b);
    StreetSpec spec;
    spec.from = tg_index[st.from];
    spec.to = tg_index[st.to];
    for (const std::uint32_t v : st.nodes) {
      spec.centreline.push_back(pos[v]);
    }
    spec.forward_lanes = l.fwd;
    spec.backward_lanes = l.bwd;
    spec.lane_width_m = l.width;
    spec.highway = wp.highway;
    spec.osm_way_id = wp.way_id;
    net.streets.push_back(std::move(spec));
  }
  return net;
}

}  // namespace coopnav::map::detail
