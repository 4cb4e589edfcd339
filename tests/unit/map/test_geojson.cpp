// GeoJSON export: valid FeatureCollection, lon/lat, one feature per lane / connector / node.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coopnav/map/geojson.hpp"

namespace coopnav::map::test
{
namespace
{

TEST(MapGeoJson, GridExportCountsAndCoordinates)
{
  const CityMap city = load_city("grid:2x3");
  const nlohmann::json doc = nlohmann::json::parse(to_geojson(city));
  EXPECT_EQ(doc["type"], "FeatureCollection");
  std::size_t lanes = 0, connectors = 0, nodes = 0;
  for (const auto & f : doc["features"]) {
    const std::string kind = f["properties"]["kind"];
    lanes += kind == "lane";
    connectors += kind == "connector";
    nodes += kind == "crossroad" || kind == "dead_end";
    if (kind == "crossroad") {
      const double lon = f["geometry"]["coordinates"][0];
      const double lat = f["geometry"]["coordinates"][1];
      EXPECT_NEAR(lat, 45.19, 0.01);  // generated maps sit at Grenoble
      EXPECT_NEAR(lon, 5.72, 0.01);
      const std::uint32_t id = f["properties"]["id"];
      const core::Vec2 back = city.projection().to_local(lat, lon);
      EXPECT_NEAR((back - city.tg().node(id).position).norm(), 0.0, 1e-6);
    }
  }
  EXPECT_EQ(lanes, city.tg().num_edges());
  EXPECT_EQ(connectors, city.report().gg_connectors);
  EXPECT_EQ(nodes, city.tg().num_nodes());
}

}  // namespace
}  // namespace coopnav::map::test
