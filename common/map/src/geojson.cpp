#include "coopnav/map/geojson.hpp"

#include <sstream>

#include <nlohmann/json.hpp>

namespace coopnav::map
{
namespace
{

nlohmann::json lon_lat(const LocalProjection & proj, const core::Vec2 & p)
{
  const core::Vec2 ll = proj.to_lat_lon(p);
  return nlohmann::json::array({ll.y(), ll.x()});
}

}  // namespace

void write_geojson(const CityMap & city, std::ostream & out)
{
  const LocalProjection & proj = city.projection();
  const TopologicalGraph & tg = city.tg();
  const GeometricGraph & gg = city.gg();
  nlohmann::json features = nlohmann::json::array();
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    const TgEdge & edge = tg.edge(e);
    nlohmann::json coords = nlohmann::json::array();
    for (const std::uint32_t n : edge.gg_nodes) {
      coords.push_back(lon_lat(proj, gg.node(n).position));
    }
    const TgStreet & st = tg.streets()[edge.street];
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
                        {"properties",
                         {{"kind", "lane"},
                          {"tg_edge", e},
                          {"from", edge.from},
                          {"to", edge.to},
                          {"street", edge.street},
                          {"highway", st.highway},
                          {"osm_way_id", st.osm_way_id},
                          {"width_m", edge.width_m},
                          {"length_m", edge.length_m},
                          {"forward", edge.forward},
                          {"has_reverse_lane", edge.has_reverse_lane()}}}});
  }
  for (std::uint32_t id = 0; id < gg.num_edges(); ++id) {
    const GgEdge & ge = gg.edge(id);
    if (ge.kind != GgEdgeKind::Connector) {
      continue;
    }
    nlohmann::json coords = nlohmann::json::array(
      {lon_lat(proj, gg.node(ge.from).position), lon_lat(proj, gg.node(ge.to).position)});
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
                        {"properties", {{"kind", "connector"}, {"gg_edge", id}, {"tg_node", ge.tg_node}}}});
  }
  for (std::uint32_t v = 0; v < tg.num_nodes(); ++v) {
    const TgNode & node = tg.node(v);
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", lon_lat(proj, node.position)}}},
                        {"properties",
                         {{"kind", node.is_crossroad() ? "crossroad" : "dead_end"},
                          {"id", v},
                          {"osm_id", node.osm_id},
                          {"radius_m", node.radius_m},
                          {"x_m", node.position.x()},
                          {"y_m", node.position.y()}}}});
  }
  const nlohmann::json doc = {
    {"type", "FeatureCollection"},
    {"source", city.source()},
    {"origin", {{"lat_deg", proj.origin_lat_deg()}, {"lon_deg", proj.origin_lon_deg()}}},
    {"features", features}};
  out << doc.dump() << '\n';
}

std::string to_geojson(const CityMap & city)
{
  std::ostringstream out;
  write_geojson(city, out);
  return out.str();
}

}  // namespace coopnav::map
