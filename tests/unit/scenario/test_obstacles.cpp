// Static obstacle placement: deterministic for (map, params), at most one per street, only on
// two-way streets, clear of both crossroad limits of the lane, where it runs straight, right of
// the lane centre line; a count the map cannot hold is refused naming obstacles.count.
// Closures: a barrier across a lane just past its crossroad, on no trip's first or last lane,
// within sight of every stop line there, each with a way around it; more than the map allows
// is refused naming the key.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"
#include "coopnav/scenario/obstacles.hpp"
#include "coopnav/core/angles.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "shared_maps.hpp"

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

// The sight bound of the default fleet on a 50 m sensor (runtime::load_fleet's formula:
// 50 - 31.25 braking - 2 - 2 control step - 1 stop margin - 2 scan period).
constexpr double kSight = 11.75;

bool reaches(const map::TopologicalGraph & tg, std::uint32_t from, std::uint32_t to,
             const std::set<std::uint32_t> & closed)
{
  std::set<std::uint32_t> seen{from};
  std::vector<std::uint32_t> todo{from};
  while (!todo.empty()) {
    const auto n = todo.back();
    todo.pop_back();
    for (const auto e : tg.node(n).out_edges) {
      if (closed.count(e) == 0 && seen.insert(tg.edge(e).to).second) {
        todo.push_back(tg.edge(e).to);
      }
    }
  }
  return seen.count(to) != 0;
}

TEST(Obstacles, ClosuresBlockTheLaneMouthInSightWithAWayAroundAndNoTripOnThem)
{
  const auto & city = grid4();
  ScenarioParams sp;
  sp.vehicles = 20;
  const auto trips = make_trips(city, sp);
  ObstacleParams p;
  p.count = 4;
  p.closures = 3;
  p.closure_sight_m = kSight;
  const auto all = place_obstacles(city, p, trips);
  ASSERT_EQ(all.size(), 7U);
  std::set<std::uint32_t> streets;
  std::set<std::uint32_t> closed;
  for (const auto & o : all) {
    EXPECT_TRUE(streets.insert(city.tg().edge(o.tg_edge).street).second) << "one per street";
    if (o.closure) {
      closed.insert(o.tg_edge);
    }
  }
  ASSERT_EQ(closed.size(), 3U);
  for (const auto & o : all) {
    if (!o.closure) {
      continue;
    }
    const auto & lane = city.tg().edge(o.tg_edge);
    const auto & limits = city.crossroad_limits(o.tg_edge);
    EXPECT_NEAR(o.lane_s_m, limits.clear_advance_m + p.closure_inset_m + 0.5 * p.closure_depth_m, 1e-9);
    EXPECT_GT(o.width_m, lane.width_m - 0.5) << "across the whole lane";
    for (const auto & t : trips) {
      EXPECT_NE(t.route.edges.front(), o.tg_edge);
      EXPECT_NE(t.route.edges.back(), o.tg_edge);
    }
    EXPECT_TRUE(reaches(city.tg(), lane.from, lane.to, closed)) << "a way around lane " << o.tg_edge;
    for (const auto in : city.tg().node(lane.from).in_edges) {
      const auto & in_lane = city.tg().edge(in);
      const core::Vec2 end = city.gg().node(in_lane.gg_nodes.back()).position;
      EXPECT_LE((end - o.centre).norm(), kSight + 1e-6) << "in sight from lane " << in;
    }
  }
  // The parked cars are where they are without closures.
  ObstacleParams parked = p;
  parked.closures = 0;
  const auto only_parked = place_obstacles(city, parked, trips);
  ASSERT_EQ(only_parked.size(), 4U);
  for (std::size_t i = 0; i < only_parked.size(); ++i) {
    EXPECT_EQ(only_parked[i].centre, all[i].centre);
  }
}

TEST(Obstacles, MoreClosuresThanTheMapAllowsAreRefusedNamingTheKey)
{
  ObstacleParams p;
  p.closures = 1000;
  p.closure_sight_m = kSight;
  try {
    place_obstacles(grid4(), p);
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError & e) {
    EXPECT_EQ(std::string(e.what()).rfind("obstacles.closures: 1000", 0), 0U) << e.what();
  }
  p.closures = 1;
  p.closure_sight_m = 0.0;  // a sensor too short to see any barrier in time
  EXPECT_THROW(place_obstacles(grid4(), p), ScenarioError);
}

// Parked cars stand where their lane runs straight (the lane's heading turns by at most
// max_bend_rad from straight_before_m before to straight_after_m past the car): Krems has
// lanes that bend sharply, and an escape into such a bend was rarely found.
TEST(Obstacles, ParkedCarsStandWhereTheLaneRunsStraight)
{
  const std::string path = coopnav::testing::shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  ObstacleParams p;
  p.count = 40;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    p.seed = seed;
    for (const auto & o : place_obstacles(city, p)) {
      const auto & lane = city.tg().edge(o.tg_edge);
      // The lane's heading at arc length s, from its GG polyline.
      const auto heading_at = [&](double s) {
        for (std::size_t i = 1; i < lane.gg_nodes.size(); ++i) {
          const core::Vec2 d = city.gg().node(lane.gg_nodes[i]).position -
                               city.gg().node(lane.gg_nodes[i - 1]).position;
          if (s <= d.norm() || i + 1 == lane.gg_nodes.size()) {
            return std::atan2(d.y(), d.x());
          }
          s -= d.norm();
        }
        return 0.0;
      };
      const double before = heading_at(o.lane_s_m - p.straight_before_m);
      for (double s = o.lane_s_m - p.straight_before_m; s <= o.lane_s_m + p.straight_after_m; s += 0.5) {
        EXPECT_LE(std::abs(core::angle_diff(heading_at(s), before)), p.max_bend_rad + 1e-9)
          << "seed " << seed << " obstacle " << o.id << " on lane " << o.tg_edge << " at s=" << s;
      }
    }
  }
}

}  // namespace
}  // namespace coopnav::scenario::test
