// A* against the Dijkstra reference.
#include <chrono>
#include <random>

#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"
#include "coopnav/routing/routing.hpp"
#include "routing_test_util.hpp"

namespace coopnav::routing::test
{
namespace
{

TEST(RoutingAStar, EqualsDijkstraOnKremsRandomPairs)
{
  const std::string path = shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  const auto & tg = city.tg();
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(tg.num_nodes() - 1));
  std::size_t astar_exp = 0, dijkstra_exp = 0;
  constexpr int kPairs = 1500;
  for (int i = 0; i < kPairs; ++i) {
    const std::uint32_t a = pick(rng);
    const std::uint32_t b = pick(rng);
    SearchStats sa, sd;
    const auto ra = astar(tg, a, b, nullptr, &sa);
    const auto rd = dijkstra(tg, a, b, nullptr, &sd);
    // The map is strongly connected: every pair has a route.
    ASSERT_TRUE(ra.has_value()) << a << " -> " << b;
    ASSERT_TRUE(rd.has_value()) << a << " -> " << b;
    EXPECT_NEAR(ra->cost_m, rd->cost_m, 1e-6) << a << " -> " << b;
    expect_valid_route(tg, *ra, a, b);
    astar_exp += sa.expansions;
    dijkstra_exp += sd.expansions;
  }
  // The heuristic pays off.
  EXPECT_LT(astar_exp, dijkstra_exp);
}

TEST(RoutingAStar, GridRoutesAndTrivialCases)
{
  const map::CityMap city = map::load_city("grid:4x4");
  const auto & tg = city.tg();
  const auto r = astar(tg, 0, 15);
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(r->cost_m, 600.0);  // Manhattan distance
  expect_valid_route(tg, *r, 0, 15);
  const auto self = astar(tg, 5, 5);
  ASSERT_TRUE(self.has_value());
  EXPECT_EQ(self->nodes, std::vector<std::uint32_t>{5});
  EXPECT_TRUE(self->edges.empty());
  EXPECT_DOUBLE_EQ(self->cost_m, 0.0);
  EXPECT_FALSE(astar(tg, 0, 99).has_value());
  EXPECT_FALSE(dijkstra(tg, 99, 0).has_value());
}

TEST(RoutingAStar, AvoidsBlockedElementsAndDetectsNoRoute)
{
  const map::CityMap city = map::load_city("grid:1x3");
  const auto & tg = city.tg();
  Blockage b;
  b.node_blocked.assign(tg.num_nodes(), 0);
  b.node_blocked[1] = 1;  // the only way from 0 to 2
  EXPECT_FALSE(astar(tg, 0, 2, &b).has_value());
  EXPECT_FALSE(dijkstra(tg, 0, 2, &b).has_value());
  EXPECT_FALSE(astar(tg, 1, 1, &b).has_value());  // blocked start
}

TEST(RoutingAStar, BlockedEverythingGivesNoRouteQuickly)
{
  const map::CityMap city = map::load_city("grid:30x30");
  const auto & tg = city.tg();
  Blockage b;
  b.edge_blocked.assign(tg.num_edges(), 1);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(astar(tg, 0, 899, &b).has_value());
  EXPECT_FALSE(dijkstra(tg, 0, 899, &b).has_value());
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(dt, 1.0);
}

}  // namespace
}  // namespace coopnav::routing::test
