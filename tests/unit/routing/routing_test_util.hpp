#ifndef COOPNAV__TESTS__ROUTING__ROUTING_TEST_UTIL_HPP_
#define COOPNAV__TESTS__ROUTING__ROUTING_TEST_UTIL_HPP_

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "shared_maps.hpp"

#include "coopnav/map/city_map.hpp"
#include "coopnav/routing/routing.hpp"

namespace coopnav::routing::test
{

using coopnav::testing::shared_map;

/// A route is continuous, starts/ends where asked, avoids blocked elements, and its cost is
/// the sum of its lanes.
inline void expect_valid_route(const map::TopologicalGraph & tg, const Route & r,
                               std::uint32_t from, std::uint32_t to,
                               const Blockage * blocked = nullptr)
{
  ASSERT_EQ(r.nodes.size(), r.edges.size() + 1);
  EXPECT_EQ(r.nodes.front(), from);
  EXPECT_EQ(r.nodes.back(), to);
  double cost = 0.0;
  for (std::size_t i = 0; i < r.edges.size(); ++i) {
    const auto & e = tg.edge(r.edges[i]);
    EXPECT_EQ(e.from, r.nodes[i]);
    EXPECT_EQ(e.to, r.nodes[i + 1]);
    if (blocked != nullptr) {
      EXPECT_TRUE(blocked->usable(tg, r.edges[i]));
    }
    cost += e.length_m;
  }
  EXPECT_NEAR(cost, r.cost_m, 1e-6);
}

}  // namespace coopnav::routing::test

#endif  // COOPNAV__TESTS__ROUTING__ROUTING_TEST_UTIL_HPP_
