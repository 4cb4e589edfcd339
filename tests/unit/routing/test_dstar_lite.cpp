// D* Lite: after every change it must agree with a fresh A* under the same blockings.
#include <chrono>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"
#include "coopnav/routing/dstar_lite.hpp"
#include "coopnav/routing/routing.hpp"
#include "routing_test_util.hpp"

namespace coopnav::routing::test
{
namespace
{

// Comparisons made, and how many of them had a route (the test must not be all "no route").
int g_compared = 0;
int g_routed = 0;

// Plans with D* Lite and with a fresh A*; both agree on existence and cost.
void expect_same_as_astar(const map::TopologicalGraph & tg, DStarLite & d, const char * when)
{
  ++g_compared;
  const auto incremental = d.plan();
  const auto fresh = astar(tg, d.start(), d.goal(), &d.blockage());
  ASSERT_EQ(incremental.has_value(), fresh.has_value())
    << when << ": " << d.start() << " -> " << d.goal();
  if (fresh) {
    ++g_routed;
    EXPECT_NEAR(incremental->cost_m, fresh->cost_m, 1e-6) << when;
    expect_valid_route(tg, *incremental, d.start(), d.goal(), &d.blockage());
  }
}

void random_blockings(const map::CityMap & city, int trials, std::uint32_t seed)
{
  const auto & tg = city.tg();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> node(0, static_cast<std::uint32_t>(tg.num_nodes() - 1));
  std::uniform_int_distribution<std::uint32_t> edge(0, static_cast<std::uint32_t>(tg.num_edges() - 1));
  g_compared = g_routed = 0;
  std::size_t incremental_exp = 0;
  std::size_t scratch_exp = 0;
  for (int t = 0; t < trials; ++t) {
    DStarLite d(tg, node(rng), node(rng));
    expect_same_as_astar(tg, d, "initial");
    std::vector<std::uint32_t> blocked_edges, blocked_nodes;
    for (int step = 0; step < 12; ++step) {
      const auto current = d.plan();
      const int action = static_cast<int>(rng() % 4);
      if (action == 0 && current && !current->edges.empty()) {
        // Block a lane on the current route: forces a real repair.
        const auto e = current->edges[rng() % current->edges.size()];
        d.set_edge_blocked(e, true);
        blocked_edges.push_back(e);
      } else if (action == 1) {
        const auto e = edge(rng);
        d.set_edge_blocked(e, true);
        blocked_edges.push_back(e);
      } else if (action == 2) {
        auto n = node(rng);
        if (n != d.start() && n != d.goal()) {
          d.set_node_blocked(n, true);
          blocked_nodes.push_back(n);
        }
      } else if (current && current->nodes.size() > 2) {
        d.move_start(current->nodes[1 + rng() % (current->nodes.size() - 2)]);  // drive on
      } else if (!blocked_edges.empty()) {
        d.set_edge_blocked(blocked_edges.back(), false);
        blocked_edges.pop_back();
      }
      expect_same_as_astar(tg, d, "after change");
      incremental_exp += d.last_expansions();
      // The same question from scratch, for the "no search from scratch" check.
      DStarLite scratch(tg, d.start(), d.goal());
      for (const auto e : blocked_edges) {
        scratch.set_edge_blocked(e, true);
      }
      for (const auto n : blocked_nodes) {
        scratch.set_node_blocked(n, true);
      }
      scratch.plan();
      scratch_exp += scratch.last_expansions();
    }
    // Unblock everything: back to the unblocked optimum.
    for (const auto e : blocked_edges) {
      d.set_edge_blocked(e, false);
    }
    for (const auto n : blocked_nodes) {
      d.set_node_blocked(n, false);
    }
    expect_same_as_astar(tg, d, "after unblocking");
  }
  EXPECT_LT(incremental_exp, scratch_exp);
  EXPECT_GT(g_routed, g_compared / 2) << g_routed << " of " << g_compared << " had a route";
  ::testing::Test::RecordProperty("compared", g_compared);
  ::testing::Test::RecordProperty("routed", g_routed);
  std::cout << "compared " << g_compared << ", routed " << g_routed << ", expansions incremental "
            << incremental_exp << " vs from scratch " << scratch_exp << "\n";
}

TEST(RoutingDStarLite, MatchesFreshAStarOnGridAfterRandomChanges)
{
  random_blockings(map::load_city("grid:8x8"), 60, 7);
}

TEST(RoutingDStarLite, MatchesFreshAStarOnKremsAfterRandomChanges)
{
  const std::string path = shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  random_blockings(map::load_city(path), 80, 11);
}

TEST(RoutingDStarLite, BlockedEverythingGivesNoRouteQuickly)
{
  const map::CityMap city = map::load_city("grid:20x20");
  const auto & tg = city.tg();
  DStarLite d(tg, 0, 399);
  ASSERT_TRUE(d.plan().has_value());
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    d.set_edge_blocked(e, true);
  }
  EXPECT_FALSE(d.plan().has_value());
  for (std::uint32_t v = 0; v < tg.num_nodes(); ++v) {
    d.set_node_blocked(v, true);
  }
  EXPECT_FALSE(d.plan().has_value());
  // Blocked start / goal.
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    d.set_edge_blocked(e, false);
  }
  for (std::uint32_t v = 1; v < tg.num_nodes(); ++v) {
    d.set_node_blocked(v, false);
  }
  EXPECT_FALSE(d.plan().has_value());  // node 0 (start) still blocked
  d.set_node_blocked(0, false);
  const auto r = d.plan();
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(r->cost_m, 3800.0);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(dt, 2.0);
}

TEST(RoutingDStarLite, StartAtGoal)
{
  const map::CityMap city = map::load_city("grid:2x2");
  DStarLite d(city.tg(), 3, 3);
  const auto r = d.plan();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->nodes, std::vector<std::uint32_t>{3});
  d.move_start(0);
  const auto r2 = d.plan();
  ASSERT_TRUE(r2.has_value());
  EXPECT_DOUBLE_EQ(r2->cost_m, 200.0);
}

}  // namespace
}  // namespace coopnav::routing::test
