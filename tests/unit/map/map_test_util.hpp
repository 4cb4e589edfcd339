// Shared helpers of the map tests.
#ifndef COOPNAV__TESTS__MAP__MAP_TEST_UTIL_HPP_
#define COOPNAV__TESTS__MAP__MAP_TEST_UTIL_HPP_

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "shared_maps.hpp"

#include "coopnav/map/city_map.hpp"
#include "coopnav/map/route.hpp"

namespace coopnav::map::test
{

using coopnav::testing::shared_map;

/// The TG edge from u to v (first by id), or kInvalidId.
inline std::uint32_t edge_between(const TopologicalGraph & tg, std::uint32_t u, std::uint32_t v)
{
  for (const auto e : tg.node(u).out_edges) {
    if (tg.edge(e).to == v) {
      return e;
    }
  }
  return kInvalidId;
}

/// Route through the given node sequence (first lane between each pair).
inline Route route_through(const TopologicalGraph & tg, const std::vector<std::uint32_t> & nodes)
{
  Route r;
  r.nodes = nodes;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    const std::uint32_t e = edge_between(tg, nodes[i], nodes[i + 1]);
    r.edges.push_back(e);
    r.cost_m += tg.edge(e).length_m;
  }
  return r;
}

/// Structural invariants every loaded city satisfies (gtest assertions).
void expect_invariants(const CityMap & city);

}  // namespace coopnav::map::test

#endif  // COOPNAV__TESTS__MAP__MAP_TEST_UTIL_HPP_
