#include <gtest/gtest.h>

#include "coopnav/kinematics/footprint.hpp"

namespace kin = coopnav::kinematics;

TEST(Footprint, CornersAroundTheRearAxle)
{
  const kin::Footprint f{4.0, 2.0, 1.0};
  const auto c = f.corners(0.0, 0.0, 0.0);
  EXPECT_NEAR(c[0].x(), -1.0, 1e-12);
  EXPECT_NEAR(c[0].y(), -1.0, 1e-12);
  EXPECT_NEAR(c[2].x(), 3.0, 1e-12);
  EXPECT_NEAR(c[2].y(), 1.0, 1e-12);
  const auto r = f.corners(1.0, 1.0, 1.5707963267948966);
  EXPECT_NEAR(r[2].x(), 0.0, 1e-12);
  EXPECT_NEAR(r[2].y(), 4.0, 1e-12);
  EXPECT_TRUE(f.contains(0.0, 0.0, 0.0, {2.9, 0.9}));
  EXPECT_FALSE(f.contains(0.0, 0.0, 0.0, {3.1, 0.0}));
  EXPECT_NEAR(f.centre(0.0, 0.0, 0.0).x(), 1.0, 1e-12);
}

TEST(Footprint, FromCarParams)
{
  const kin::CarParams car;
  const kin::Footprint f = kin::Footprint::from(car);
  EXPECT_DOUBLE_EQ(f.length_m, car.length_m);
  EXPECT_DOUBLE_EQ(f.width_m, car.width_m);
  EXPECT_DOUBLE_EQ(f.rear_axle_offset_m, car.rear_axle_offset_m);
}
