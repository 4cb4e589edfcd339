// Street network -> GG/TG on a hand-made OSM file: tags, layouts, connectivity filter.
#include <algorithm>

#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"
#include "map_test_util.hpp"

namespace coopnav::map::test
{
namespace
{

std::uint32_t node_with_osm_id(const TopologicalGraph & tg, std::int64_t osm_id)
{
  for (std::uint32_t v = 0; v < tg.num_nodes(); ++v) {
    if (tg.node(v).osm_id == osm_id) {
      return v;
    }
  }
  return kInvalidId;
}

TEST(MapBuildCity, TinyTownTagsAndDroppedSpur)
{
  const CityMap city = load_city(std::string(TEST_RESOURCES_DIR) + "/maps/tiny_town.osm");
  const TopologicalGraph & tg = city.tg();
  const LoadReport & r = city.report();
  EXPECT_EQ(r.osm_nodes, 5u);
  EXPECT_EQ(r.osm_ways, 5u);
  EXPECT_EQ(r.drivable_ways, 4u);  // the footway is not drivable
  EXPECT_EQ(tg.num_nodes(), 4u);   // osm 1, 2, 3, 4; 5 only reachable one-way: dropped
  EXPECT_EQ(tg.num_edges(), 7u);
  ASSERT_EQ(r.dropped_parts.size(), 1u);
  EXPECT_EQ(r.dropped_parts[0].sample_osm_node, 5);
  EXPECT_EQ(r.dropped_parts[0].lanes, 1u);
  EXPECT_TRUE(r.dropped_parts[0].attached);

  const auto n1 = node_with_osm_id(tg, 1);
  const auto n2 = node_with_osm_id(tg, 2);
  const auto n3 = node_with_osm_id(tg, 3);
  const auto n4 = node_with_osm_id(tg, 4);
  ASSERT_NE(n1, kInvalidId);
  ASSERT_NE(n4, kInvalidId);
  EXPECT_TRUE(tg.node(n3).is_dead_end());  // its one-way spur was dropped
  EXPECT_TRUE(tg.node(n2).is_crossroad());
  EXPECT_TRUE(tg.node(n1).is_crossroad());  // degree 2, but the lane layout changes there

  // oneway=yes + lanes=2: two lanes 2 -> 4, adjacent, none back.
  std::vector<std::uint32_t> up;
  for (const auto e : tg.node(n2).out_edges) {
    if (tg.edge(e).to == n4) {
      up.push_back(e);
    }
  }
  ASSERT_EQ(up.size(), 2u);
  EXPECT_EQ(tg.edge(up[0]).adjacent, std::vector<std::uint32_t>{up[1]});
  EXPECT_FALSE(tg.edge(up[0]).has_reverse_lane());
  EXPECT_EQ(edge_between(tg, n4, n2), kInvalidId);
  // oneway=-1, width=4: one lane driven against the digitisation (4 -> 1), 4 m wide.
  const auto down = edge_between(tg, n4, n1);
  ASSERT_NE(down, kInvalidId);
  EXPECT_FALSE(tg.edge(down).forward);
  EXPECT_DOUBLE_EQ(tg.edge(down).width_m, 4.0);
  EXPECT_EQ(edge_between(tg, n1, n4), kInvalidId);
  // Two-way residential: default 1 lane per direction, 3 m.
  const auto e12 = edge_between(tg, n1, n2);
  ASSERT_NE(e12, kInvalidId);
  EXPECT_DOUBLE_EQ(tg.edge(e12).width_m, 3.0);
  EXPECT_TRUE(tg.edge(e12).has_reverse_lane());
  expect_invariants(city);
}

TEST(MapBuildCity, RoundaboutRingIsCutAndOneWay)
{
  // A square ring of degree-2 nodes with no other street: cut at one node, driven one way.
  StreetNetwork net;
  net.nodes = {{core::Vec2(0, 0), 7}};
  StreetSpec ring;
  ring.from = ring.to = 0;
  ring.centreline = {{0, 0}, {30, 0}, {30, 30}, {0, 30}, {0, 0}};
  ring.backward_lanes = 0;
  net.streets.push_back(ring);
  const CityMap city = build_city(net, "ring", LocalProjection());
  EXPECT_EQ(city.tg().num_nodes(), 1u);
  EXPECT_EQ(city.tg().num_edges(), 1u);
  EXPECT_NEAR(city.tg().edge(0).length_m, 120.0, 1e-9);
  expect_invariants(city);
}

}  // namespace
}  // namespace coopnav::map::test
