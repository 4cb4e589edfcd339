// coopnav-map: inspect a city map, route on it, export it as GeoJSON.
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <string>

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

  bool geojson = false;
  std::string out_path = "-";
  auto * exp = app.add_subcommand("export", "Write the map as GeoJSON");
  exp->add_option("FILE", file, "map")->required();
  exp->add_flag("--geojson", geojson, "GeoJSON FeatureCollection (the only format)")->required();
  exp->add_option("OUT", out_path, "output file, '-' for stdout");

  CLI11_PARSE(app, argc, argv);
  try {
    const CityMap city = coopnav::map::load_city(file);
    if (*info) {
      print_info(city);
      return 0;
    }
    if (*route) {
      return print_route(city, from, to);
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
