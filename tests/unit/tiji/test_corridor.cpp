#include <gtest/gtest.h>

#include <cmath>

#include "coopnav/core/angles.hpp"
#include "coopnav/tiji/corridor.hpp"
#include "coopnav/tiji/corridor_builder.hpp"

namespace tiji = coopnav::tiji;
using coopnav::core::kPi;
using coopnav::core::Vec2;

TEST(Corridor, StraightProjection)
{
  const tiji::Corridor c({Vec2{0, 0}, Vec2{10, 0}, Vec2{20, 0}}, 3.5);
  EXPECT_DOUBLE_EQ(c.length_m(), 20.0);
  const auto p = c.project({12.0, 1.0});
  EXPECT_NEAR(p.s_m, 12.0, 1e-12);
  EXPECT_NEAR(p.lateral_m, 1.0, 1e-12);
  EXPECT_NEAR(c.project({5.0, -0.5}).lateral_m, -0.5, 1e-12);
  // Open ends extend the end segments.
  EXPECT_NEAR(c.project({-2.0, 0.3}).s_m, -2.0, 1e-12);
  EXPECT_NEAR(c.heading_rad(7.0), 0.0, 1e-12);
  EXPECT_NEAR(c.curvature_1pm(7.0), 0.0, 1e-12);
}

TEST(Corridor, ArcHeadingAndCurvature)
{
  const tiji::Corridor c = tiji::build_corridor({}, {{10, 0}, {kPi / 2 * 10, 0.1}, {10, 0}}, 3.5, 0.5);
  EXPECT_NEAR(c.length_m(), 20 + kPi * 5, 2e-3);  // chords of a 0.5 m-sampled arc
  const double s_mid = 10 + kPi * 2.5;
  EXPECT_NEAR(c.heading_rad(s_mid), kPi / 4, 1e-3);
  EXPECT_NEAR(c.curvature_1pm(s_mid), 0.1, 1e-3);
  EXPECT_NEAR(c.heading_rad(c.length_m()), kPi / 2, 1e-9);
  const Vec2 end = c.position(c.length_m());
  EXPECT_NEAR(end.x(), 20.0, 1e-6);
  EXPECT_NEAR(end.y(), 20.0, 1e-6);
  // A point 1 m towards the turn centre (10, 10) from the arc midpoint is 1 m to the left.
  const Vec2 on = c.position(s_mid);
  const Vec2 inward = on + (Vec2{10, 10} - on).normalized();
  const auto pr = c.project(inward);
  EXPECT_NEAR(pr.lateral_m, 1.0, 1e-2);
  EXPECT_NEAR(c.max_abs_curvature_1pm(0, 30), 0.1, 1e-3);
}

TEST(Corridor, FootprintInsideAndOutside)
{
  const tiji::Corridor c({Vec2{0, 0}, Vec2{50, 0}}, 3.5);
  const coopnav::kinematics::Footprint f{4.0, 1.75, 0.8};
  EXPECT_TRUE(c.contains_footprint(f, 10.0, 0.0, 0.0, 10.0, 0.0));
  EXPECT_FALSE(c.contains_footprint(f, 10.0, 1.0, 0.0, 10.0, 0.0));
  EXPECT_FALSE(c.contains_footprint(f, 10.0, 0.0, 0.6, 10.0, 0.0));  // nose out
  EXPECT_TRUE(c.contains_footprint(f, 10.0, 0.0, 0.1, 10.0, 0.0));
}

TEST(Corridor, PerPointWidths)
{
  const tiji::Corridor c({Vec2{0, 0}, Vec2{10, 0}}, std::vector<double>{3.0, 5.0});
  EXPECT_NEAR(c.lane_width_m(5.0), 4.0, 1e-12);
}
