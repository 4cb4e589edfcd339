// Lane exits: where a car that follows its corridor has part of its body outside its lane.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "coopnav/map/city_map.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/tiji/itinerary_corridor.hpp"
#include "coopnav/tiji/lane_exits.hpp"

namespace
{
using coopnav::core::Vec2;
namespace map = coopnav::map;
namespace tiji = coopnav::tiji;

constexpr double kStep = 0.5;
const coopnav::kinematics::Footprint kBody{4.0, 1.8, 0.8};

// The vehicles' corridor options for streets (vehicle/src/onboard.cpp): corners at most 0.5 m
// inside the corner point, but never tighter than 1.15 times the car's turning radius.
tiji::CorridorOptions street_options()
{
  tiji::CorridorOptions o;
  o.max_corner_offset_m = 2.5;
  o.street_corner_offset_m = 0.5;
  o.u_turn_radius_m = 1.15 * 2.5 / std::tan(0.55);
  o.min_corner_radius_m = o.u_turn_radius_m;
  return o;
}

std::vector<tiji::LaneExit> exits_of(const map::Itinerary & it)
{
  const tiji::Corridor c = tiji::corridor_from_itinerary(it, 0.0, 1e18, street_options());
  return tiji::lane_exits(c, it, tiji::itinerary_s_along(c, it, kStep), kStep, kBody, 0.2);
}

TEST(LaneExits, NoneOnAStraightOrAGentleBend)
{
  EXPECT_TRUE(exits_of(map::Itinerary::from_polyline({{0, 0}, {100, 0}}, 3.0)).empty());
  const double a = 20.0 * M_PI / 180.0;
  EXPECT_TRUE(exits_of(map::Itinerary::from_polyline(
                         {{0, 0}, {50, 0}, {50 + 50 * std::cos(a), 50 * std::sin(a)}}, 3.0))
                .empty());
}

TEST(LaneExits, ItineraryArcLengthsAlongTheCorridorNeverDecrease)
{
  const auto it = map::Itinerary::from_polyline({{0, 0}, {50, 0}, {50, 3}, {0, 3}}, 3.0);
  tiji::CorridorOptions o = street_options();
  const tiji::Corridor c = tiji::corridor_from_itinerary(it, 0.0, 1e18, o);  // a U-turn loop
  const auto s = tiji::itinerary_s_along(c, it, kStep);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(c.length_m() / kStep) + 2);
  for (std::size_t j = 1; j < s.size(); ++j) {
    EXPECT_GE(s[j], s[j - 1]);
  }
  EXPECT_NEAR(s.back(), it.length_m(), 0.5);
  // The loop reaches well beyond the 3 m lane, within 25 m of the corner (s = 50) only.
  const auto exits = exits_of(it);
  ASSERT_FALSE(exits.empty());
  double deepest = 0.0;
  for (const auto & x : exits) {
    deepest = std::max(deepest, x.depth_m);
    EXPECT_GT(s[static_cast<std::size_t>(x.cs_begin_m / kStep)], 25.0);
    EXPECT_LT(s[static_cast<std::size_t>(x.cs_end_m / kStep)], 75.0);
  }
  EXPECT_GT(deepest, 2.0);
}

// The two 2.25 m lanes of one two-way street with a 90-degree bend (tests/resources/maps): the
// car turning left there cuts into the oncoming lane over one stretch around the bend; the
// bend is the only place either lane is left.
TEST(LaneExits, ASharpBendOfATwoWayStreet)
{
  const map::CityMap city = map::load_city(std::string(TEST_RESOURCES_DIR) + "/maps/sharp_bend.osm");
  ASSERT_EQ(city.tg().num_edges(), 2u);
  int left_turners = 0;
  for (std::uint32_t e = 0; e < 2; ++e) {
    map::Route route;
    route.nodes = {city.tg().edge(e).from, city.tg().edge(e).to};
    route.edges = {e};
    const map::Itinerary it(city, route);
    double bend_s = 0.0;
    double turn = 0.0;
    for (std::size_t i = 1; i + 1 < it.points().size(); ++i) {
      const double t = std::remainder(it.heading_rad(it.arc_lengths()[i]) -
                                        it.heading_rad(it.arc_lengths()[i - 1]), 2.0 * M_PI);
      if (std::abs(t) > std::abs(turn)) {
        turn = t;
        bend_s = it.arc_lengths()[i];
      }
    }
    ASSERT_NEAR(std::abs(turn), M_PI / 2, 0.1);
    const tiji::Corridor c = tiji::corridor_from_itinerary(it, 0.0, 1e18, street_options());
    const auto s = tiji::itinerary_s_along(c, it, kStep);
    const auto exits = exits_of(it);
    SCOPED_TRACE("lane " + std::to_string(e) + (turn > 0 ? " (left turn)" : " (right turn)"));
    for (const auto & x : exits) {
      // Around the bend (a body length either side of the fillet), nowhere else.
      EXPECT_GT(s[static_cast<std::size_t>(x.cs_begin_m / kStep)], bend_s - 10.0);
      EXPECT_LT(s[static_cast<std::size_t>(x.cs_end_m / kStep)], bend_s + 10.0);
      EXPECT_LE(x.cs_begin_m, x.cs_end_m);
    }
    if (turn > 0) {
      ++left_turners;
      ASSERT_EQ(exits.size(), 1u);
      // The street bound (0.5 m inside the corner) would make a 0.7 m arc; the car's turning
      // radius is asked for, as far as 2.5 m inside the corner allows (a 3.4 m arc): a body
      // corner ends up beyond the lane's edge by more than the tolerance.
      EXPECT_GT(exits[0].depth_m, 0.3);
    }
  }
  EXPECT_EQ(left_turners, 1);
}

}  // namespace
