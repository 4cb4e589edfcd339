// l-psi leader-follower control (eq 5.40-5.42): the rate equations agree with the geometry,
// the linearising control converges, and a bounded 5-car platoon under leader braking keeps
// its gaps without amplifying them down the string.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "coopnav/core/angles.hpp"
#include "coopnav/platoon/l_psi.hpp"

namespace coopnav::platoon::test
{
namespace
{

constexpr double kPi = 3.141592653589793;

// Unicycle step: what eq 5.42 (theta_dot = omega) and the position kinematics say.
void advance(Motion & m, double dt)
{
  m.x_m += m.v_mps * std::cos(m.theta_rad) * dt;
  m.y_m += m.v_mps * std::sin(m.theta_rad) * dt;
  m.theta_rad += m.omega_radps * dt;
}

// A follower placed so that its control point sits at (l, psi) from the leader.
Motion place_behind(const Motion & leader, const Formation & f, double d, double v)
{
  Motion m;
  m.theta_rad = leader.theta_rad;
  const double px = leader.x_m + f.l_m * std::cos(leader.theta_rad + f.psi_rad);
  const double py = leader.y_m + f.l_m * std::sin(leader.theta_rad + f.psi_rad);
  m.x_m = px - d * std::cos(m.theta_rad);
  m.y_m = py - d * std::sin(m.theta_rad);
  m.v_mps = v;
  return m;
}

}  // namespace

TEST(LPsi, MeasureInvertsThePlacement)
{
  const Motion leader{3.0, -2.0, 0.7, 5.0, 0.0};
  const Formation f{9.0, kPi - 0.2};
  const Motion follower = place_behind(leader, f, 1.5, 5.0);
  const Formation m = measure(leader, follower, 1.5);
  EXPECT_NEAR(m.l_m, 9.0, 1e-12);
  EXPECT_NEAR(m.psi_rad, kPi - 0.2, 1e-12);
}

TEST(LPsi, RatesAgreeWithFiniteDifferencesOfTheGeometry)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double d = 1.5;
  const double dt = 1e-6;
  for (int i = 0; i < 500; ++i) {
    Motion leader{10 * u(rng), 10 * u(rng), kPi * u(rng), 5 + 5 * u(rng), 0.3 * u(rng)};
    const Formation f{6.0 + 4.0 * (u(rng) + 1.0), kPi * u(rng)};
    Motion follower = place_behind(leader, f, d, 5 + 5 * u(rng));
    follower.theta_rad += 0.5 * u(rng);
    follower.omega_radps = 0.3 * u(rng);
    const Formation before = measure(leader, follower, d);
    const Formation r = rates(leader, follower, d);
    advance(leader, dt);
    advance(follower, dt);
    const Formation after = measure(leader, follower, d);
    EXPECT_NEAR((after.l_m - before.l_m) / dt, r.l_m, 1e-4) << "case " << i;
    EXPECT_NEAR(core::wrap_angle(after.psi_rad - before.psi_rad) / dt, r.psi_rad, 1e-4) << "case " << i;
  }
}

TEST(LPsi, ControlGivesTheCommandedFirstOrderRates)
{
  const Gains g{0.8, 1.2, 1.5};
  const Motion leader{0.0, 0.0, 0.3, 7.0, 0.1};
  Motion follower = place_behind(leader, {11.0, kPi - 0.4}, g.d_m, 6.0);
  const Formation want{8.0, kPi};
  const Command c = l_psi_control(leader, follower, want, g);
  follower.v_mps = c.v_mps;
  follower.omega_radps = c.omega_radps;
  const Formation r = rates(leader, follower, g.d_m);
  EXPECT_NEAR(r.l_m, 0.8 * (8.0 - 11.0), 1e-9);
  EXPECT_NEAR(r.psi_rad, 1.2 * 0.4, 1e-9);
}

TEST(LPsi, FollowerConvergesBehindAStraightAndATurningLeader)
{
  for (const double omega : {0.0, 0.05}) {
    const Gains g{1.0, 1.0, 1.5};
    Motion leader{0.0, 0.0, 0.0, 8.0, omega};
    Motion follower = place_behind(leader, {12.0, kPi - 0.3}, g.d_m, 8.0);
    const Formation want{8.0, kPi};
    const double dt = 0.01;
    for (int k = 0; k < 3000; ++k) {
      const Command c = l_psi_control(leader, follower, want, g);
      follower.v_mps = c.v_mps;
      follower.omega_radps = c.omega_radps;
      advance(leader, dt);
      advance(follower, dt);
    }
    const Formation m = measure(leader, follower, g.d_m);
    EXPECT_NEAR(m.l_m, 8.0, 0.01) << "omega " << omega;
    EXPECT_NEAR(core::wrap_angle(m.psi_rad - kPi), 0.0, 1e-3) << "omega " << omega;
  }
}

// Five cars in a lane, each following the one ahead with l-psi, with the car's bounds
// (speed in [0, v_max], |a| <= a_max). The leader cruises, brakes hard to a stop, waits and
// drives off; the first follower starts 1.5 m too far back.
TEST(LPsi, FiveCarPlatoonUnderBrakingHasNoGapAmplificationAndNoCollision)
{
  const Gains g{1.0, 1.0, 1.5};
  const double a_max = 3.0;
  const double v_max = 14.0;
  const double length = 4.0;
  const Formation want{8.0, kPi};
  std::vector<Motion> cars(5);
  cars[0] = Motion{100.0, 0.0, 0.0, 10.0, 0.0};
  for (std::size_t i = 1; i < cars.size(); ++i) {
    cars[i] = place_behind(cars[i - 1], {want.l_m + (i == 1 ? 1.5 : 0.0), kPi}, g.d_m, 10.0);
  }
  std::vector<double> max_error(cars.size(), 0.0);
  double min_bumper_gap = 1e9;
  const double dt = 0.01;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * dt;
    // Leader: cruise 5 s, brake at 2.5 m/s^2 to a stop, stand, then accelerate at 2 m/s^2.
    double a0 = 0.0;
    if (t >= 5.0 && t < 20.0) {
      a0 = -2.5;
    } else if (t >= 25.0) {
      a0 = 2.0;
    }
    std::vector<Command> commands(cars.size());
    for (std::size_t i = 1; i < cars.size(); ++i) {
      commands[i] = l_psi_control(cars[i - 1], cars[i], want, g);
    }
    cars[0].v_mps = std::clamp(cars[0].v_mps + a0 * dt, 0.0, 10.0);
    for (std::size_t i = 1; i < cars.size(); ++i) {
      const double a = std::clamp((commands[i].v_mps - cars[i].v_mps) / dt, -a_max, a_max);
      cars[i].v_mps = std::clamp(cars[i].v_mps + a * dt, 0.0, v_max);
      cars[i].omega_radps = commands[i].omega_radps;
    }
    for (auto & c : cars) {
      advance(c, dt);
    }
    for (std::size_t i = 1; i < cars.size(); ++i) {
      const double l = measure(cars[i - 1], cars[i], g.d_m).l_m;
      if (t > 1.0) {  // after the first follower's initial offset has been taken in
        max_error[i] = std::max(max_error[i], std::abs(l - want.l_m));
      }
      const double axle_gap = std::hypot(cars[i - 1].x_m - cars[i].x_m, cars[i - 1].y_m - cars[i].y_m);
      min_bumper_gap = std::min(min_bumper_gap, axle_gap - length);
    }
  }
  // Each follower feeds forward the speed of the car ahead as it was at the start of the
  // step, so braking leaves an error of about a dt / k_l = 0.025 m behind every car; down
  // the string it must not grow (measured: +0.05 % per car, a second-order effect of the
  // step; amplification would show as a ratio well above 1).
  for (std::size_t i = 2; i < cars.size(); ++i) {
    EXPECT_LE(max_error[i], 1.01 * max_error[i - 1]) << "gap error grows at follower " << i;
    EXPECT_LT(max_error[i], 0.05) << "follower " << i;
  }
  EXPECT_LT(max_error[1], 1.5);  // the initial offset decays
  EXPECT_GT(min_bumper_gap, 2.0);
  EXPECT_NEAR(cars.back().v_mps, cars.front().v_mps, 0.5);  // all drive off together
}

}  // namespace coopnav::platoon::test
