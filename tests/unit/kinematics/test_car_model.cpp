#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "coopnav/kinematics/car_model.hpp"

namespace kin = coopnav::kinematics;

namespace
{

kin::State random_state(std::mt19937 & rng, const kin::CarParams & car)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return {20.0 * u(rng) - 10.0, 20.0 * u(rng) - 10.0, 6.0 * u(rng) - 3.0,
          (2.0 * u(rng) - 1.0) * car.phi_max_rad, u(rng) * car.v_max_mps};
}

}  // namespace

TEST(CarModel, DerivativeIsEq514)
{
  const kin::CarParams car;
  const kin::State s{1.0, 2.0, 0.3, 0.2, 5.0};
  const kin::State d = kin::derivative(s, {0.5, -0.1}, car);
  EXPECT_DOUBLE_EQ(d.x_m, 5.0 * std::cos(0.3));
  EXPECT_DOUBLE_EQ(d.y_m, 5.0 * std::sin(0.3));
  EXPECT_DOUBLE_EQ(d.theta_rad, 5.0 * std::tan(0.2) / car.wheelbase_m);
  EXPECT_DOUBLE_EQ(d.phi_rad, -0.1);
  EXPECT_DOUBLE_EQ(d.v_mps, 0.5);
}

// Property: whatever is asked, the admissible control and the state after the step respect
// every bound of eq 5.15 (v and phi are linear in the step, so the ends suffice).
TEST(CarModel, AdmissibleControlKeepsEveryBound)
{
  const kin::CarParams car;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const kin::State s = random_state(rng, car);
    const kin::Control desired{10.0 * u(rng), 3.0 * u(rng)};
    const double dt = 0.01 + 0.2 * std::abs(u(rng));
    const kin::Control a = kin::admissible_control(s, desired, dt, car);
    ASSERT_TRUE(kin::within_bounds(s, a, car));
    const kin::State n = kin::step_rk4(s, a, dt, car);
    ASSERT_TRUE(kin::within_bounds(n, a, car, 1e-12)) << "v " << n.v_mps << " phi " << n.phi_rad;
    // Re-deriving never increases the magnitude beyond the truncated control.
    ASSERT_LE(std::abs(a.a_mps2), std::min(std::abs(desired.a_mps2), car.a_max_mps2) + 1e-12);
    ASSERT_LE(std::abs(a.zeta_radps),
              std::min(std::abs(desired.zeta_radps), car.zeta_max_radps) + 1e-12);
  }
}

TEST(CarModel, ReportsWhichBoundActed)
{
  const kin::CarParams car;
  kin::Clip ca = kin::Clip::kNone;
  kin::Clip cz = kin::Clip::kNone;
  kin::admissible_control({0, 0, 0, 0, 5.0}, {9.0, 0.1}, 0.05, car, ca, cz);
  EXPECT_EQ(ca, kin::Clip::kRate);
  EXPECT_EQ(cz, kin::Clip::kNone);
  const kin::Control u =
    kin::admissible_control({0, 0, 0, car.phi_max_rad - 0.01, car.v_max_mps - 0.01}, {1.0, 0.5},
                            0.1, car, ca, cz);
  EXPECT_EQ(ca, kin::Clip::kState);
  EXPECT_EQ(cz, kin::Clip::kState);
  EXPECT_NEAR(u.a_mps2, 0.1, 1e-12);
  EXPECT_NEAR(u.zeta_radps, 0.1, 1e-12);
}

// RK4 with dt = 0.05 s (the Tiji step) against a 100x finer reference, over 5 s of random
// held controls at speed: the measured worst end-position error is 6.4e-6 m (heading 2.3e-8 rad);
// asserted at 1e-4 m.
TEST(CarModel, Rk4AtPlanningStepMatchesFineReference)
{
  const kin::CarParams car;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_pos = 0.0;
  double worst_heading = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    kin::State coarse = random_state(rng, car);
    kin::State fine = coarse;
    for (int k = 0; k < 100; ++k) {  // 100 steps of 0.05 s
      const kin::Control want{car.a_max_mps2 * u(rng), car.zeta_max_radps * u(rng)};
      const kin::Control c = kin::admissible_control(coarse, want, 0.05, car);
      coarse = kin::step_rk4(coarse, c, 0.05, car);
      fine = kin::integrate(fine, c, 0.05, 100, car);
    }
    worst_pos = std::max(worst_pos, std::hypot(coarse.x_m - fine.x_m, coarse.y_m - fine.y_m));
    worst_heading = std::max(worst_heading, std::abs(coarse.theta_rad - fine.theta_rad));
  }
  RecordProperty("worst_position_error_m", std::to_string(worst_pos));
  std::printf("RK4 dt=0.05 s vs dt=0.0005 s over 5 s: worst position error %.3g m, heading %.3g rad\n",
              worst_pos, worst_heading);
  EXPECT_LT(worst_pos, 1e-4);
  EXPECT_LT(worst_heading, 1e-5);
}

TEST(CarModel, Rk4IsFourthOrder)
{
  const kin::CarParams car;
  const kin::State s0{0.0, 0.0, 0.1, 0.3, 10.0};
  const kin::Control u{0.5, -0.2};
  const kin::State ref = kin::integrate(s0, u, 2.0, 4000, car);
  auto err = [&](int n) {
    const kin::State s = kin::integrate(s0, u, 2.0, n, car);
    return std::hypot(s.x_m - ref.x_m, s.y_m - ref.y_m);
  };
  const double ratio = err(20) / err(40);
  EXPECT_GT(ratio, 12.0);
  EXPECT_LT(ratio, 20.0);
}

TEST(CarModel, ResimulateReplaysHeldControls)
{
  const kin::CarParams car;
  kin::Trajectory tr;
  kin::State s{0, 0, 0, 0, 3.0};
  for (int k = 0; k < 40; ++k) {
    const kin::Control c = kin::admissible_control(s, {1.0, 0.2}, 0.05, car);
    tr.push_back({0.05 * k, s, c});
    s = kin::step_rk4(s, c, 0.05, car);
  }
  tr.push_back({2.0, s, {}});
  const kin::State r = kin::resimulate(tr, 1, car);
  EXPECT_NEAR(r.x_m, s.x_m, 1e-12);
  EXPECT_NEAR(r.theta_rad, s.theta_rad, 1e-12);
}

// The closed form equals centring the steering at full rate, simulated (constant speed).
TEST(CarModel, HeadingChangeToCentreSteeringMatchesSimulation)
{
  const kin::CarParams car;
  std::mt19937 rng(7);
  for (int i = 0; i < 200; ++i) {
    kin::State s = random_state(rng, car);
    const double predicted = kin::heading_change_to_centre_steering_rad(s, car);
    const double theta0 = s.theta_rad;
    const double dt = 1e-3;
    while (std::abs(s.phi_rad) > 1e-12) {
      const double zeta = -std::copysign(car.zeta_max_radps, s.phi_rad);
      const double step = std::min(dt, std::abs(s.phi_rad) / car.zeta_max_radps);
      s = kin::step_rk4(s, {0.0, zeta}, step, car);
    }
    EXPECT_NEAR(s.theta_rad - theta0, predicted, 1e-6) << "sample " << i;
  }
  EXPECT_NEAR(kin::heading_change_to_centre_steering_rad({0, 0, 0, 0.4, 7.5}, car), 0.411, 1e-3);
  EXPECT_NEAR(kin::heading_change_to_centre_steering_rad({0, 0, 0, -0.4, 7.5}, car), -0.411, 1e-3);
}
