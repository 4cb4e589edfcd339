// Static obstacle placement: deterministic for (map, params), at most one per street, only on
// two-way streets, clear of both crossroad limits of the lane, right of the lane centre line;
// a count the map cannot hold is refused naming obstacles.count.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"
#include "coopnav/scenario/obstacles.hpp"
#include "coopnav/scenario/scenario.hpp"

namespace coopnav::scenario::test
{
namespace
{

const map::CityMap & grid4()
{
  static const map::CityMap city = map::load_city("grid:4x4");
  return city;
}

TEST(Obstacles, NoneByDefault) { EXPECT_TRUE(place_obstacles(grid4(), ObstacleParams{}).empty()); }

TEST(Obstacles, SameParamsSamePlacesOtherSeedOtherPlaces)
{
  ObstacleParams p;
  p.count = 8;
  const auto a = place_obstacles(grid4(), p);
  const auto b = place_obstacles(grid4(), p);
  ASSERT_EQ(a.size(), 8U);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].tg_edge, b[i].tg_edge);
    EXPECT_EQ(a[i].centre, b[i].centre);
  }
  p.seed = 2;
  const auto c = place_obstacles(grid4(), p);
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    same += a[i].tg_edge == c[i].tg_edge ? 1 : 0;
  }
  EXPECT_LT(same, 8);
}

TEST(Obstacles, OnePerTwoWayStreetClearOfCrossroadsRightOfTheCentreLine)
{
  const auto & city = grid4();
  ObstacleParams p;
  p.count = 12;
  std::set<std::uint32_t> streets;
  for (const auto & o : place_obstacles(city, p)) {
    const auto & lane = city.tg().edge(o.tg_edge);
    EXPECT_TRUE(lane.has_reverse_lane());
    EXPECT_TRUE(streets.insert(lane.street).second) << "one per street";
    const auto & limits = city.crossroad_limits(o.tg_edge);
    EXPECT_GE(o.lane_s_m - 0.5 * o.length_m, limits.clear_advance_m + p.clear_of_crossroads_m - 1e-9);
    EXPECT_LE(o.lane_s_m + 0.5 * o.length_m,
              lane.lane_length_m - limits.stop_setback_m - p.clear_of_crossroads_m + 1e-6);
    // The lane's start and end points: the centre lies right of the line between them (the
    // generated city's lanes are straight).
    const core::Vec2 a = city.gg().node(lane.gg_nodes.front()).position;
    const core::Vec2 b = city.gg().node(lane.gg_nodes.back()).position;
    const core::Vec2 d = (b - a).normalized();
    const core::Vec2 r = o.centre - a;
    EXPECT_NEAR(d.x() * r.y() - d.y() * r.x(), -p.lateral_offset_m, 1e-6) << "right of the lane";
  }
}

TEST(Obstacles, MoreThanTheMapHoldsIsRefusedNamingTheKey)
{
  ObstacleParams p;
  p.count = 1000;
  try {
    place_obstacles(grid4(), p);
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError & e) {
    EXPECT_EQ(std::string(e.what()).rfind("obstacles.count: 1000", 0), 0U) << e.what();
  }
}

}  // namespace
}  // namespace coopnav::scenario::test
