#include <gtest/gtest.h>

#include <cmath>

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

TEST(Footprint, OverlapSeparatingAxis)
{
  const kin::Footprint f{4.0, 2.0, 1.0};
  const kin::PlacedFootprint a{f, 0.0, 0.0, 0.0};
  // Nose to tail with 0.5 m of gap: apart, but a 0.3 m margin on each side closes it.
  const kin::PlacedFootprint behind{f, -4.5, 0.0, 0.0};
  EXPECT_FALSE(kin::footprints_overlap(a, behind));
  EXPECT_TRUE(kin::footprints_overlap(a, behind, 0.3));
  // Side by side in neighbouring lanes 3.5 m apart: no overlap.
  EXPECT_FALSE(kin::footprints_overlap(a, {f, 0.0, 3.5, 0.0}));
  // Crossing at right angles through the middle: overlap.
  EXPECT_TRUE(kin::footprints_overlap(a, {f, 1.0, -1.0, M_PI_2}));
  // Rotated 45 deg near a corner: the boxes' bounding boxes overlap, the bodies do not.
  EXPECT_FALSE(kin::footprints_overlap(a, {f, 3.8, 1.8, M_PI_4}));
  // Symmetric.
  const kin::PlacedFootprint c{f, 2.5, 1.5, 0.7};
  EXPECT_EQ(kin::footprints_overlap(a, c), kin::footprints_overlap(c, a));
}
