// coopnav-map: inspect a city map, route on it, export it as GeoJSON.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "coopnav/map/city_map.hpp"
#include "coopnav/map/geojson.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/routing/routing.hpp"

namespace
{

using coopnav::map::CityMap;

void print_info(const CityMap & city)
{
  const auto & r = city.report();
  const auto & bb = city.bbox();
  std::cout << std::fixed << std::setprecision(1);
  std::cout << "source: " << city.source() << "\n";
  if (r.osm_ways > 0) {
    std::cout << "osm: " << r.osm_nodes << " nodes, " << r.osm_ways << " ways, "
              << r.drivable_ways << " drivable, " << r.skipped_ways << " skipped, "
              << r.missing_node_refs << " missing node refs\n";
  }
  std::cout << "tg nodes: " << r.tg_nodes << "\n"
            << "tg edges (lanes): " << r.tg_edges << "\n"
            << "crossroads: " << r.crossroads << "\n"
            << "dead ends: " << r.dead_ends << "\n"
            << "streets: " << r.streets << "\n"
            << "gg nodes: " << r.gg_nodes << "\n"
            << "gg edges: " << r.gg_edges << " (" << r.gg_connectors << " connectors)\n"
            << "lane length: " << r.lane_length_m / 1000.0 << " km\n"
            << "stop lines: " << r.stop_lines << " at crossroads, " << r.stop_lines_set_back
            << " set back (max " << r.max_stop_setback_m << " m), " << r.stop_lines_capped
            << " capped; " << r.clear_points_capped << " clearing points capped\n"
            << "bbox: [" << bb.min.x() << ", " << bb.min.y() << "] - [" << bb.max.x() << ", "
            << bb.max.y() << "] m (" << bb.max.x() - bb.min.x() << " x " << bb.max.y() - bb.min.y()
            << " m)\n"
            << "strongly connected: " << r.tg_nodes << " of " << r.candidate_nodes << " nodes, "
            << r.tg_edges << " of " << r.candidate_lanes << " lanes (" << r.strong_components
            << " components)\n"
            << "dropped: " << r.dropped_nodes << " nodes, " << r.dropped_lanes << " lanes, "
            << r.dropped_lane_length_m << " m in " << r.dropped_parts.size() << " parts";
  if (r.degenerate_streets > 0) {
    std::cout << ", " << r.degenerate_streets << " degenerate streets";
  }
  std::cout << "\n";
  const std::size_t shown = std::min<std::size_t>(r.dropped_parts.size(), 10);
  for (std::size_t i = 0; i < shown; ++i) {
    const auto & p = r.dropped_parts[i];
    std::cout << "  part " << i << ": " << p.nodes << " nodes, " << p.lanes << " lanes, "
              << p.lane_length_m << " m, " << (p.attached ? "attached" : "island");
    if (p.sample_osm_node != 0) {
      std::cout << ", e.g. osm node " << p.sample_osm_node;
    }
    std::cout << "\n";
  }
  if (shown < r.dropped_parts.size()) {
    std::cout << "  ... " << r.dropped_parts.size() - shown << " more\n";
  }
}

int print_route(const CityMap & city, std::uint32_t from, std::uint32_t to)
{
  const auto & tg = city.tg();
  if (from >= tg.num_nodes() || to >= tg.num_nodes()) {
    std::cerr << "error: node ids must be in 0.." << tg.num_nodes() - 1 << "\n";
    return 2;
  }
  const auto route = coopnav::routing::astar(tg, from, to);
  if (!route) {
    std::cout << "no route from " << from << " to " << to << "\n";
    return 1;
  }
  const coopnav::map::Itinerary it(city, *route);
  std::cout << std::fixed << std::setprecision(1) << "cost: " << route->cost_m << " m\n"
            << "itinerary: " << it.length_m() << " m, " << it.points().size() << " points, "
            << it.crossroads().size() << " crossroads passed\n"
            << "nodes:";
  for (const auto n : route->nodes) {
    std::cout << " " << n;
  }
  std::cout << "\nedges:";
  for (const auto e : route->edges) {
    std::cout << " " << e;
  }
  std::cout << "\n";
  return 0;
}

double percentile(std::vector<double> v, double q)
{
  if (v.empty()) {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

/// Distribution of the stop-line setbacks and clearing-point advances, and every capped one.
void print_stop_lines(const CityMap & city)
{
  const auto & tg = city.tg();
  std::vector<double> stop;
  std::vector<double> clear;
  std::vector<double> turn_round;
  std::size_t turn_round_capped = 0;
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    const auto & lim = city.crossroad_limits(e);
    if (tg.node(tg.edge(e).to).is_crossroad()) {
      stop.push_back(lim.stop_setback_m);
    }
    if (tg.node(tg.edge(e).to).is_dead_end() && tg.edge(e).has_reverse_lane()) {
      turn_round.push_back(lim.turn_round_setback_m);
      turn_round_capped += lim.turn_round_capped ? 1 : 0;
    }
    if (tg.node(tg.edge(e).from).is_crossroad()) {
      clear.push_back(lim.clear_advance_m);
    }
  }
  const auto & p = city.stop_line_params();
  std::cout << std::fixed << std::setprecision(2) << "car " << p.car_length_m << " x "
            << p.car_width_m << " m, clearance " << p.clearance_m << " m, cap "
            << p.max_setback_m << " m\n";
  auto row = [](const char * name, const std::vector<double> & v) {
    const auto positive = std::count_if(v.begin(), v.end(), [](double x) { return x > 0.0; });
    std::cout << name << ": " << v.size() << ", " << positive << " > 0, median "
              << percentile(v, 0.5) << " m, p90 " << percentile(v, 0.9) << " m, p99 "
              << percentile(v, 0.99) << " m, max " << percentile(v, 1.0) << " m\n";
  };
  row("stop setbacks", stop);
  row("clear advances", clear);
  row("turn-round setbacks (dead ends)", turn_round);
  std::cout << "turn-round setbacks capped (no trip ends there): " << turn_round_capped << "\n";
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    const auto & lim = city.crossroad_limits(e);
    const auto & edge = tg.edge(e);
    if (lim.stop_capped) {
      std::cout << "capped stop line: lane " << e << " (" << edge.lane_length_m << " m) into node "
                << edge.to << " (osm " << tg.node(edge.to).osm_id << "): " << lim.stop_setback_m
                << " m\n";
    }
    if (lim.clear_capped) {
      std::cout << "capped clearing point: lane " << e << " (" << edge.lane_length_m
                << " m) out of node " << edge.from << " (osm " << tg.node(edge.from).osm_id
                << "): " << lim.clear_advance_m << " m\n";
    }
  }
}

/// One crossroad's stop line per in-lane and clearing point per out-lane, for reading a run's
/// trace against the map (where a car must stand, where it is clear).
int print_crossroad_limits(const CityMap & city, std::uint32_t node)
{
  const auto & tg = city.tg();
  if (node >= tg.num_nodes()) {
    std::cerr << "error: node " << node << " is not in the map (" << tg.num_nodes()
              << " TG nodes)\n";
    return 2;
  }
  const auto & n = tg.node(node);
  std::cout << std::fixed << std::setprecision(2) << "node " << node << " (osm " << n.osm_id
            << ")" << (n.is_crossroad() ? "" : ", not a crossroad") << "\n";
  for (const std::uint32_t e : n.in_edges) {
    const auto & lim = city.crossroad_limits(e);
    if (n.is_dead_end()) {
      std::cout << "  in-lane " << e << " from node " << tg.edge(e).from << " (" << tg.edge(e).lane_length_m
                << " m): turn-round setback " << lim.turn_round_setback_m << " m before its end"
                << (lim.turn_round_capped ? " (capped)" : "") << "; the U-turn is back on the lane out "
                << lim.turn_round_rejoin_m << " m along it\n";
      continue;
    }
    std::cout << "  in-lane " << e << " from node " << tg.edge(e).from << " ("
              << tg.edge(e).lane_length_m << " m): stop line " << lim.stop_setback_m
              << " m before its end" << (lim.stop_capped ? " (capped)" : "") << "\n";
  }
  for (const std::uint32_t e : n.out_edges) {
    const auto & lim = city.crossroad_limits(e);
    std::cout << "  out-lane " << e << " to node " << tg.edge(e).to << " ("
              << tg.edge(e).lane_length_m << " m): clearing point " << lim.clear_advance_m
              << " m past its start" << (lim.clear_capped ? " (capped)" : "") << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"coopnav-map: inspect, route on and export a city map (OSM file or grid:RxC)"};
  app.require_subcommand(1);
  std::string file;

  auto * info = app.add_subcommand("info", "Counts, bounding box and what the import dropped");
  info->add_option("FILE", file, "map: .osm/.osm.gz/.osm.pbf path or grid:RxC[:block_m]")->required();

  std::uint32_t from = 0;
  std::uint32_t to = 0;
  auto * route = app.add_subcommand("route", "A* route between two TG nodes");
  route->add_option("FILE", file, "map")->required();
  route->add_option("--from", from, "start TG node id")->required();
  route->add_option("--to", to, "goal TG node id")->required();

  auto * stops = app.add_subcommand(
    "stop-lines", "Geometric stop lines and clearing points: distribution and capped ones");
  stops->add_option("FILE", file, "map")->required();
  std::optional<std::uint32_t> stops_node;
  stops->add_option("--node", stops_node, "only this TG node: each lane's stop line or clearing point");
  bool polygon_only = false;
  stops->add_flag("--polygon-only", polygon_only,
                  "solve for the itineraries' polygons only, not the lines cars drive (as before session 26)");

  bool geojson = false;
  std::string out_path = "-";
  auto * exp = app.add_subcommand("export", "Write the map as GeoJSON");
  exp->add_option("FILE", file, "map")->required();
  exp->add_flag("--geojson", geojson, "GeoJSON FeatureCollection (the only format)")->required();
  exp->add_option("OUT", out_path, "output file, '-' for stdout");

  CLI11_PARSE(app, argc, argv);
  try {
    coopnav::map::StopLineParams lines;
    lines.driven_lines = !polygon_only;
    const CityMap city = coopnav::map::load_city(file, lines);
    if (*info) {
      print_info(city);
      return 0;
    }
    if (*route) {
      return print_route(city, from, to);
    }
    if (*stops) {
      if (stops_node) {
        return print_crossroad_limits(city, *stops_node);
      }
      print_stop_lines(city);
      return 0;
    }
    if (out_path == "-") {
      coopnav::map::write_geojson(city, std::cout);
    } else {
      std::ofstream out(out_path);
      if (!out) {
        std::cerr << "error: cannot write " << out_path << "\n";
        return 2;
      }
      coopnav::map::write_geojson(city, out);
      std::cerr << "wrote " << out_path << " (" << city.tg().num_edges() << " lanes)\n";
    }
    return 0;
  } catch (const coopnav::map::MapError & e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
