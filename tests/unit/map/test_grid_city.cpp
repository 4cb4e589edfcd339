// The generated grid city (grid:RxC[:block_m]).
#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"
#include "map_test_util.hpp"

namespace coopnav::map::test
{
namespace
{

TEST(MapGridCity, ThreeByThreeCounts)
{
  const CityMap city = load_city("grid:3x3");
  const TopologicalGraph & tg = city.tg();
  EXPECT_EQ(city.source(), "grid:3x3");
  EXPECT_EQ(tg.num_nodes(), 9u);
  EXPECT_EQ(tg.num_crossroads(), 9u);
  EXPECT_EQ(tg.num_dead_ends(), 0u);
  EXPECT_EQ(tg.streets().size(), 12u);   // 3 * 2 horizontal + 3 * 2 vertical
  EXPECT_EQ(tg.num_edges(), 24u);        // two-way, one lane per direction
  EXPECT_EQ(city.gg().num_nodes(), 48u);  // straight lanes: two vertices each
  // Connectors: sum over nodes of in * out = 4 corners * 2*2 + 4 sides * 3*3 + centre 4*4.
  EXPECT_EQ(city.report().gg_connectors, 4u * 4 + 4 * 9 + 16);
  EXPECT_EQ(city.report().dropped_nodes, 0u);
  EXPECT_EQ(city.report().strong_components, 1u);
  for (const TgEdge & e : tg.edges()) {
    EXPECT_DOUBLE_EQ(e.length_m, 100.0);
    EXPECT_DOUBLE_EQ(e.width_m, 3.5);
    EXPECT_TRUE(e.has_reverse_lane());
    EXPECT_EQ(e.adjacent.size(), 1u);  // the opposite lane of the same street
    // Set back by the crossroad radius (half the street width) at both ends.
    EXPECT_NEAR(e.lane_length_m, 100.0 - 2 * 3.5, 1e-9);
  }
  // Node id = row * cols + col, at (col * block, row * block).
  EXPECT_EQ(tg.node(5).position, core::Vec2(200.0, 100.0));
  EXPECT_EQ(tg.nearest_node(core::Vec2(190.0, 110.0)), 5u);
  expect_invariants(city);
}

TEST(MapGridCity, LanesAreOffsetToTheRight)
{
  const CityMap city = load_city("grid:1x2");
  const TopologicalGraph & tg = city.tg();
  const std::uint32_t e = edge_between(tg, 0, 1);  // driving +x: right is -y
  ASSERT_NE(e, kInvalidId);
  for (const auto n : tg.edge(e).gg_nodes) {
    EXPECT_NEAR(city.gg().node(n).position.y(), -1.75, 1e-9);
  }
  const std::uint32_t back = edge_between(tg, 1, 0);
  for (const auto n : tg.edge(back).gg_nodes) {
    EXPECT_NEAR(city.gg().node(n).position.y(), 1.75, 1e-9);
  }
  EXPECT_EQ(tg.edge(e).reverse_lane, back);
  EXPECT_EQ(tg.num_dead_ends(), 2u);
  EXPECT_DOUBLE_EQ(tg.node(0).radius_m, 0.0);  // dead ends: no set back, U-turn connector
  expect_invariants(city);
}

TEST(MapGridCity, BlockLengthAndDeterminism)
{
  const CityMap a = load_city("grid:4x5:50");
  const CityMap b = load_city("grid:4x5:50");
  EXPECT_EQ(a.tg().num_nodes(), 20u);
  EXPECT_EQ(a.tg().num_edges(), 2u * (4 * 4 + 3 * 5));
  EXPECT_EQ(a.tg().node(19).position, core::Vec2(200.0, 150.0));
  ASSERT_EQ(a.gg().num_nodes(), b.gg().num_nodes());
  for (std::uint32_t i = 0; i < a.gg().num_nodes(); ++i) {
    EXPECT_EQ(a.gg().node(i).position, b.gg().node(i).position);
  }
  EXPECT_EQ(a.source(), "grid:4x5:50");
  expect_invariants(a);
}

TEST(MapGridCity, MultiLaneStreetsLinkAdjacentLanes)
{
  GridParams p;
  p.rows = 2;
  p.cols = 2;
  p.lanes_per_direction = 2;
  const CityMap city = make_grid_city(p);
  EXPECT_EQ(city.tg().num_edges(), 4u * 4);
  for (const TgEdge & e : city.tg().edges()) {
    // Outer lanes have one neighbour, inner lanes two (same-direction and opposite).
    EXPECT_EQ(e.adjacent.size(), (e.slot == 0 || e.slot == 3) ? 1u : 2u);
  }
  expect_invariants(city);
}

TEST(MapGridCity, BadSpecsThrow)
{
  for (const char * spec : {"grid:", "grid:3", "grid:3x", "grid:0x3", "grid:1x1", "grid:3x3:",
                            "grid:3x3:abc", "grid:3x3:0.5", "grid:ax3"}) {
    try {
      load_city(spec);
      ADD_FAILURE() << spec << " did not throw";
    } catch (const MapError & e) {
      EXPECT_NE(std::string(e.what()).find(spec), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace coopnav::map::test
