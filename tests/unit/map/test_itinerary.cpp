// Itinerary: position / heading / curvature / projection round trips.
#include <cmath>

#include <gtest/gtest.h>

#include "coopnav/core/angles.hpp"
#include "coopnav/map/itinerary.hpp"
#include "map_test_util.hpp"

namespace coopnav::map::test
{
namespace
{

TEST(MapItinerary, StraightGridRoute)
{
  const CityMap city = load_city("grid:3x3");
  const Route route = route_through(city.tg(), {0, 1, 2});
  const Itinerary it(city, route);
  // Two lanes of 93 m (set back 3.5 m at each crossroad) and a 7 m straight connector.
  EXPECT_NEAR(it.length_m(), 93.0 + 7.0 + 93.0, 1e-9);
  EXPECT_TRUE(it.position(0.0).isApprox(core::Vec2(3.5, -1.75)));
  EXPECT_TRUE(it.position(it.length_m()).isApprox(core::Vec2(196.5, -1.75)));
  ASSERT_EQ(it.crossroads().size(), 1u);
  const auto & pass = it.crossroads()[0];
  EXPECT_EQ(pass.node, 1u);
  EXPECT_NEAR(pass.entry_s_m, 93.0, 1e-9);
  EXPECT_NEAR(pass.exit_s_m, 100.0, 1e-9);
  EXPECT_EQ(pass.in_edge, route.edges[0]);
  EXPECT_EQ(pass.out_edge, route.edges[1]);
  EXPECT_NEAR(it.distance_to_next_crossroad_m(10.0), 83.0, 1e-9);
  EXPECT_DOUBLE_EQ(it.distance_to_next_crossroad_m(95.0), 0.0);
  EXPECT_TRUE(std::isinf(it.distance_to_next_crossroad_m(120.0)));
  EXPECT_DOUBLE_EQ(it.lane_width_m(50.0), 3.5);
  ASSERT_EQ(it.lanes().size(), 2u);
  EXPECT_NEAR(it.lanes()[1].begin_s_m, 100.0, 1e-9);
  for (double s = 0.0; s <= it.length_m(); s += 7.3) {
    EXPECT_NEAR(it.heading_rad(s), 0.0, 1e-12);
    EXPECT_NEAR(it.curvature(s), 0.0, 1e-12);
  }
}

TEST(MapItinerary, TurningRouteRoundTrips)
{
  const CityMap city = load_city("grid:3x3");
  // 0 -> 1 -> 4 -> 5 -> 8: left, right, left.
  const Itinerary it(city, route_through(city.tg(), {0, 1, 4, 5, 8}));
  ASSERT_EQ(it.crossroads().size(), 3u);
  const double len = it.length_m();
  ASSERT_GT(len, 350.0);
  for (double s = 0.0; s <= len; s += 1.7) {
    const core::Vec2 p = it.position(s);
    // Projection of a point on the itinerary gives back its arc length.
    EXPECT_NEAR(it.project(p), s, 1e-6) << "s=" << s;
    // Off-path points (1 m to the right of a straight lane) project to the same s.
    const double h = it.heading_rad(s);
    const double ds = 1e-4;
    if (s + ds < len) {
      const core::Vec2 d = it.position(s + ds) - p;
      EXPECT_NEAR(core::angle_diff(std::atan2(d.y(), d.x()), h), 0.0, 1e-6) << "s=" << s;
    }
  }
  // Curvature integrates to the total change of heading (+90 -90 +90 degrees).
  double integral = 0.0;
  const double step = 0.01;
  for (double s = 0.5 * step; s < len; s += step) {
    integral += it.curvature(s) * step;
  }
  EXPECT_NEAR(integral, 0.5 * core::kPi, 1e-3);
  // A point beside a lane projects onto it.
  const core::Vec2 beside = it.position(40.0) + core::Vec2(0.0, -1.0);
  EXPECT_NEAR(it.project(beside), 40.0, 1e-9);
}

TEST(MapItinerary, CircleCurvature)
{
  const double r = 20.0;
  std::vector<core::Vec2> pts;
  for (int i = 0; i <= 180; ++i) {
    const double a = core::deg_to_rad(i);
    pts.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  const Itinerary it = Itinerary::from_polyline(pts, 3.0);
  EXPECT_NEAR(it.length_m(), core::kPi * r, 0.01);
  for (double s = 1.0; s < it.length_m() - 1.0; s += 0.9) {
    EXPECT_NEAR(it.curvature(s), 1.0 / r, 1e-4) << s;
    const core::Vec2 p = it.position(s);
    EXPECT_NEAR(p.norm(), r, 0.01);
    // Heading is tangent: perpendicular to the radius, turning left.
    EXPECT_NEAR(core::angle_diff(it.heading_rad(s), std::atan2(p.y(), p.x()) + 0.5 * core::kPi), 0.0,
                core::deg_to_rad(0.6));
    EXPECT_NEAR(it.project(p * 1.1), s, 0.05);
  }
  // Reversed: curvature changes sign.
  std::vector<core::Vec2> rev(pts.rbegin(), pts.rend());
  EXPECT_NEAR(Itinerary::from_polyline(rev, 3.0).curvature(10.0), -1.0 / r, 1e-4);
}

TEST(MapItinerary, SingleNodeRouteIsAPoint)
{
  const CityMap city = load_city("grid:2x2");
  Route r;
  r.nodes = {3};
  const Itinerary it(city, r);
  EXPECT_DOUBLE_EQ(it.length_m(), 0.0);
  EXPECT_EQ(it.position(5.0), city.tg().node(3).position);
  EXPECT_DOUBLE_EQ(it.project(core::Vec2(0, 0)), 0.0);
  EXPECT_TRUE(it.crossroads().empty());
}

TEST(MapItinerary, ClampsOutsideArcLength)
{
  const Itinerary it = Itinerary::from_polyline({{0, 0}, {10, 0}, {10, 0}, {10, 10}}, 3.0);
  EXPECT_EQ(it.points().size(), 3u);  // duplicate dropped
  EXPECT_EQ(it.position(-5.0), core::Vec2(0, 0));
  EXPECT_EQ(it.position(50.0), core::Vec2(10, 10));
  EXPECT_NEAR(it.heading_rad(15.0), 0.5 * core::kPi, 1e-12);
  EXPECT_NEAR(it.project(core::Vec2(20, 20)), 20.0, 1e-12);
}

// Out and back along one street, 3 m apart: the window picks the pass the vehicle is on.
TEST(MapItinerary, ProjectionWithinAWindow)
{
  const Itinerary it = Itinerary::from_polyline({{0, 0}, {50, 0}, {50, 3}, {0, 3}}, 3.0);
  const core::Vec2 p(10.0, 1.4);  // nearer the way out
  EXPECT_NEAR(it.project(p), 10.0, 1e-12);
  EXPECT_NEAR(it.project(p, 0.0, 30.0), 10.0, 1e-12);
  EXPECT_NEAR(it.project(p, 80.0, 100.0), 93.0, 1e-12);  // on the way back: 50 + 3 + 40
  // The answer stays inside the window (clamped to its ends), and to [0, length].
  EXPECT_NEAR(it.project(p, 20.0, 30.0), 20.0, 1e-12);
  EXPECT_NEAR(it.project(p, -10.0, 5.0), 5.0, 1e-12);
  EXPECT_NEAR(it.project(core::Vec2(-5.0, 3.0), 90.0, 200.0), 103.0, 1e-12);
  // An empty window is its low end.
  EXPECT_NEAR(it.project(p, 12.0, 11.0), 12.0, 1e-12);
}

}  // namespace
}  // namespace coopnav::map::test
