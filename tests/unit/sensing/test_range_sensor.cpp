// The simulated range sensor: exact ranges to box faces, misses beyond range or outside the
// field of view, the nearest of two shapes, noise only on returns, and bad parameters refused.
#include <gtest/gtest.h>

#include <cmath>

#include "coopnav/sensing/range_sensor.hpp"

namespace coopnav::sensing
{
namespace
{

RangeSensorParams exact(int rays, double fov)
{
  RangeSensorParams p;
  p.rays = rays;
  p.fov_rad = fov;
  p.noise_sd_m = 0.0;
  p.range_m = 30.0;
  return p;
}

TEST(RayDistance, FacesCornersMissesAndInside)
{
  const Shape b = box({10.0, 0.0}, 0.0, 4.0, 2.0);  // x in [8, 12], y in [-1, 1]
  EXPECT_NEAR(ray_distance({0, 0}, {1, 0}, b), 8.0, 1e-12);
  EXPECT_NEAR(ray_distance({10, -5}, {0, 1}, b), 4.0, 1e-12);
  EXPECT_TRUE(std::isinf(ray_distance({0, 0}, {-1, 0}, b)));
  EXPECT_TRUE(std::isinf(ray_distance({0, 1.5}, {1, 0}, b)));
  EXPECT_DOUBLE_EQ(ray_distance({10, 0}, {1, 0}, b), 0.0);
  // Rotated 90 deg: now x in [9, 11], y in [-2, 2].
  const Shape r = box({10.0, 0.0}, M_PI / 2, 4.0, 2.0);
  EXPECT_NEAR(ray_distance({0, 0}, {1, 0}, r), 9.0, 1e-9);
  EXPECT_NEAR(ray_distance({10, 10}, {0, -1}, r), 8.0, 1e-9);
}

TEST(RangeSensor, SeesTheNearestShapeInItsFieldAndRange)
{
  const RangeSensor sensor(exact(3, M_PI / 2));  // rays at -45, 0, +45 deg
  const std::vector<Shape> world{box({10, 0}, 0, 2, 2), box({6, 0}, 0, 2, 2),
                                 box({-10, 0}, 0, 2, 2), box({40, 40}, 0, 2, 2)};
  std::mt19937 rng(1);
  const Scan s = sensor.scan({0, 0}, 0.0, world, rng);
  ASSERT_EQ(s.ranges_m.size(), 3u);
  EXPECT_NEAR(s.angles_rad[0], -M_PI / 4, 1e-12);
  EXPECT_TRUE(s.hit[1]);
  EXPECT_NEAR(s.ranges_m[1], 5.0, 1e-12);  // the nearer box's face, not the far one's
  EXPECT_FALSE(s.hit[0]);
  EXPECT_FALSE(s.hit[2]);
  EXPECT_DOUBLE_EQ(s.ranges_m[0], 30.0);
  // Turned around it sees the box behind.
  const Scan back = sensor.scan({0, 0}, M_PI, world, rng);
  EXPECT_TRUE(back.hit[1]);
  EXPECT_NEAR(back.ranges_m[1], 9.0, 1e-9);
  // A shape beyond the range is not seen.
  const Scan far = sensor.scan({0, 0}, M_PI / 4, {box({40, 40}, 0, 2, 2)}, rng);
  EXPECT_FALSE(far.hit[1]);
}

TEST(RangeSensor, NoiseOnlyOnReturnsAndWithTheConfiguredSpread)
{
  RangeSensorParams p = exact(1, 0.0);
  p.noise_sd_m = 0.05;
  const RangeSensor sensor(p);
  std::mt19937 rng(3);
  double sum = 0.0, sum2 = 0.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const Scan s = sensor.scan({0, 0}, 0.0, {box({11, 0}, 0, 2, 2)}, rng);
    sum += s.ranges_m[0];
    sum2 += s.ranges_m[0] * s.ranges_m[0];
    EXPECT_DOUBLE_EQ(sensor.scan({0, 0}, M_PI, {box({11, 0}, 0, 2, 2)}, rng).ranges_m[0], 30.0);
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 10.0, 0.005);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), 0.05, 0.005);
}

TEST(RangeSensor, RefusesImpossibleParameters)
{
  RangeSensorParams p;
  p.rays = 0;
  EXPECT_THROW(RangeSensor{p}, std::invalid_argument);
  p = RangeSensorParams{};
  p.range_m = 0.0;
  EXPECT_THROW(RangeSensor{p}, std::invalid_argument);
}

}  // namespace
}  // namespace coopnav::sensing
