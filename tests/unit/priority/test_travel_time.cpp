// fastest_travel against the closed-form kinematics of "full acceleration, then cruise".
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "coopnav/priority/travel_time.hpp"

namespace coopnav::priority::test
{
namespace
{

constexpr double kTol = 1e-9;

TEST(PriorityTravelTime, AccelerationPhaseOnly)
{
  // From rest at 2 m/s^2, 16 m are covered after t = sqrt(2 * 16 / 2) = 4 s, at 8 m/s < v_max.
  const Travel t = fastest_travel(16.0, 0.0, 10.0, 2.0);
  EXPECT_NEAR(t.time_s, 4.0, kTol);
  EXPECT_NEAR(t.end_speed_mps, 8.0, kTol);
  // From 3 m/s: 3 t + t^2 = 10 -> t = 2 s, end speed 3 + 2 * 2 = 7 m/s.
  const Travel u = fastest_travel(10.0, 3.0, 10.0, 2.0);
  EXPECT_NEAR(u.time_s, 2.0, kTol);
  EXPECT_NEAR(u.end_speed_mps, 7.0, kTol);
}

TEST(PriorityTravelTime, AccelerationThenCruise)
{
  // 0 -> 10 m/s at 2 m/s^2: 5 s over 25 m; the other 75 m at 10 m/s take 7.5 s.
  const Travel t = fastest_travel(100.0, 0.0, 10.0, 2.0);
  EXPECT_NEAR(t.time_s, 12.5, kTol);
  EXPECT_NEAR(t.end_speed_mps, 10.0, kTol);
  // 6 -> 10 m/s at 1 m/s^2: 4 s over (100 - 36) / 2 = 32 m; then 68 m at 10 m/s = 6.8 s.
  const Travel u = fastest_travel(100.0, 6.0, 10.0, 1.0);
  EXPECT_NEAR(u.time_s, 10.8, kTol);
  EXPECT_NEAR(u.end_speed_mps, 10.0, kTol);
}

TEST(PriorityTravelTime, ExactlyTheAccelerationDistance)
{
  const Travel t = fastest_travel(25.0, 0.0, 10.0, 2.0);
  EXPECT_NEAR(t.time_s, 5.0, kTol);
  EXPECT_NEAR(t.end_speed_mps, 10.0, kTol);
}

TEST(PriorityTravelTime, StartSpeedIsClamped)
{
  // Above v_max: clamped to v_max, so 50 m take 50 / 10 = 5 s.
  const Travel fast = fastest_travel(50.0, 15.0, 10.0, 2.0);
  EXPECT_NEAR(fast.time_s, 5.0, kTol);
  EXPECT_NEAR(fast.end_speed_mps, 10.0, kTol);
  // Negative speed is treated as standing still.
  const Travel neg = fastest_travel(16.0, -3.0, 10.0, 2.0);
  EXPECT_NEAR(neg.time_s, 4.0, kTol);
  EXPECT_NEAR(neg.end_speed_mps, 8.0, kTol);
  // Exactly v_max: pure cruise.
  const Travel cruise = fastest_travel(30.0, 10.0, 10.0, 2.0);
  EXPECT_NEAR(cruise.time_s, 3.0, kTol);
  EXPECT_NEAR(cruise.end_speed_mps, 10.0, kTol);
}

TEST(PriorityTravelTime, ZeroDistance)
{
  const Travel rest = fastest_travel(0.0, 0.0, 10.0, 2.0);
  EXPECT_NEAR(rest.time_s, 0.0, kTol);
  EXPECT_NEAR(rest.end_speed_mps, 0.0, kTol);
  const Travel moving = fastest_travel(0.0, 4.0, 10.0, 2.0);
  EXPECT_NEAR(moving.time_s, 0.0, kTol);
  EXPECT_NEAR(moving.end_speed_mps, 4.0, kTol);
  const Travel over = fastest_travel(0.0, 12.0, 10.0, 2.0);
  EXPECT_NEAR(over.time_s, 0.0, kTol);
  EXPECT_NEAR(over.end_speed_mps, 10.0, kTol);
}

// Position reached after time t under "accelerate at a from v0 up to vmax, then cruise".
double distance_after(double t, double v0, double vmax, double a)
{
  const double t1 = (vmax - v0) / a;
  if (t <= t1) {
    return v0 * t + 0.5 * a * t * t;
  }
  return v0 * t1 + 0.5 * a * t1 * t1 + vmax * (t - t1);
}

TEST(PriorityTravelTime, RandomInputsMatchForwardKinematics)
{
  std::mt19937 rng(424242);
  std::uniform_real_distribution<double> dist(0.0, 300.0);
  std::uniform_real_distribution<double> vmax_d(1.0, 20.0);
  std::uniform_real_distribution<double> a_d(0.3, 5.0);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const double d = dist(rng);
    const double vmax = vmax_d(rng);
    const double a = a_d(rng);
    const double v0 = vmax * frac(rng);
    const Travel t = fastest_travel(d, v0, vmax, a);
    ASSERT_GE(t.time_s, 0.0);
    // Integrating the motion forward over the returned time covers exactly d ...
    EXPECT_NEAR(distance_after(t.time_s, v0, vmax, a), d, 1e-6 * std::max(1.0, d));
    // ... and ends at the speed reached by then.
    EXPECT_NEAR(t.end_speed_mps, std::min(vmax, v0 + a * t.time_s), 1e-9 * vmax);
    // Nothing beats cruising at v_max all along, and the end speed respects the bound.
    EXPECT_GE(t.time_s, d / vmax - 1e-9);
    EXPECT_LE(t.end_speed_mps, vmax + 1e-12);
    EXPECT_GE(t.end_speed_mps, v0 - 1e-12);
    // Farther takes longer; a faster start never arrives later.
    EXPECT_GE(fastest_travel(d + 1.0, v0, vmax, a).time_s, t.time_s);
    EXPECT_LE(fastest_travel(d, std::min(vmax, v0 + 0.5), vmax, a).time_s, t.time_s + 1e-12);
  }
}

// With an end-speed bound (a turn at the end): accelerate, cruise, brake to the bound.
TEST(PriorityTravelTime, EndSpeedBound)
{
  // 100 m from rest, v_max 10, a = b = 2, end at most 4 m/s: 25 m to reach 10 m/s, 21 m to
  // brake to 4 m/s, 54 m of cruise: 5 + 3 + 5.4 s.
  const Travel t = fastest_travel(100.0, 0.0, 10.0, 2.0, 4.0, 2.0);
  EXPECT_NEAR(t.time_s, 5.0 + 3.0 + 5.4, kTol);
  EXPECT_NEAR(t.end_speed_mps, 4.0, kTol);
  // Too short to reach v_max: peak speed sqrt((2 d a b + b v0^2 + a ve^2) / (a + b)), here
  // 20 m at a = b = 2 from 0 to at most 4 m/s: peak sqrt((160 + 32) / 4) = 6.93 m/s.
  const Travel s = fastest_travel(20.0, 0.0, 10.0, 2.0, 4.0, 2.0);
  const double peak = std::sqrt(48.0);
  EXPECT_NEAR(s.time_s, peak / 2.0 + (peak - 4.0) / 2.0, kTol);
  // A bound it never reaches is no bound; a bound at v_max is the plain fastest travel.
  EXPECT_NEAR(fastest_travel(3.0, 0.0, 10.0, 2.0, 4.0, 2.0).time_s,
              fastest_travel(3.0, 0.0, 10.0, 2.0).time_s, kTol);
  EXPECT_NEAR(fastest_travel(80.0, 3.0, 10.0, 2.0, 10.0, 1.0).time_s,
              fastest_travel(80.0, 3.0, 10.0, 2.0).time_s, kTol);
  // Too fast to brake down to it: braking all the way, arriving above it.
  const Travel late = fastest_travel(9.0, 10.0, 10.0, 2.0, 0.0, 2.0);
  EXPECT_NEAR(late.end_speed_mps, 8.0, kTol);
  EXPECT_NEAR(late.time_s, 1.0, kTol);
}

TEST(PriorityTravelTime, EndSpeedBoundRandomProfiles)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dist(0.0, 150.0), speed(0.0, 12.0), rate(0.3, 4.0);
  for (int i = 0; i < 200; ++i) {
    const double d = dist(rng);
    const double vmax = 1.0 + speed(rng);
    const double v0 = std::min(vmax, speed(rng));
    const double ve = speed(rng);
    const double a = rate(rng);
    const double b = rate(rng);
    const Travel t = fastest_travel(d, v0, vmax, a, ve, b);
    const Travel free = fastest_travel(d, v0, vmax, a);
    EXPECT_GE(t.time_s, free.time_s - 1e-9);
    EXPECT_LE(t.end_speed_mps, std::max(std::min(ve, vmax), std::sqrt(std::max(0.0, v0 * v0 - 2.0 * b * d))) + 1e-9);
    // Simulate the fastest admissible driving: as fast as a, v_max and the braking still
    // possible before the end allow, and compare the arrival.
    double x = 0.0, v = v0, time = 0.0;
    const double h = 2e-4;
    const double v_cap = std::min(ve, vmax);
    while (x < d && time < t.time_s + 1.0) {
      const double v_allow = std::sqrt(v_cap * v_cap + 2.0 * b * std::max(0.0, d - x - v * h));
      const double acc = std::clamp((std::min(vmax, v_allow) - v) / h, -b, a);
      const double vn = std::max(0.0, v + acc * h);
      x += 0.5 * (v + vn) * h;
      v = vn;
      time += h;
    }
    EXPECT_NEAR(time, t.time_s, 0.01 + 1e-3 * t.time_s)
      << d << " " << v0 << " " << vmax << " " << ve << " " << a << " " << b;
  }
}

}  // namespace
}  // namespace coopnav::priority::test
