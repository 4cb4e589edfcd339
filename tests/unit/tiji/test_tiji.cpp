#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "coopnav/core/angles.hpp"
#include "coopnav/tiji/tiji.hpp"
#include "random_problems.hpp"

namespace tiji = coopnav::tiji;
namespace kin = coopnav::kinematics;

namespace
{

// Every sample of a trajectory respects every bound of eq 5.15.
::testing::AssertionResult respects_bounds(const kin::Trajectory & tr, const kin::CarParams & car)
{
  for (const auto & s : tr) {
    if (!kin::within_bounds(s.state, s.control, car, 1e-9)) {
      return ::testing::AssertionFailure()
             << "t=" << s.t_s << " v=" << s.state.v_mps << " phi=" << s.state.phi_rad
             << " a=" << s.control.a_mps2 << " zeta=" << s.control.zeta_radps;
    }
  }
  return ::testing::AssertionSuccess();
}

// Tolerances implied by the default weights and epsilon = 1 (see tiji::Params).
void expect_within_tolerances(const tiji::State & f, const tiji::State & g)
{
  EXPECT_LE(std::abs(f.x_m - g.x_m), 0.1);
  EXPECT_LE(std::abs(f.y_m - g.y_m), 0.1);
  EXPECT_LE(std::abs(coopnav::core::angle_diff(f.theta_rad, g.theta_rad)), 0.02);
  EXPECT_LE(std::abs(f.phi_rad - g.phi_rad), 0.05);
  EXPECT_LE(std::abs(f.v_mps - g.v_mps), 0.1);
}

void run_reachable(tiji::TimeMode mode, unsigned seed)
{
  const tiji::Solver solver;
  std::mt19937 rng(seed);
  constexpr int kProblems = 2000;
  int successes = 0;
  for (int i = 0; i < kProblems; ++i) {
    const tiji::Problem pb = tiji::testing::reachable_problem(rng, solver, mode);
    const tiji::Result r = solver.solve(pb);
    ASSERT_TRUE(respects_bounds(r.trajectory, solver.car())) << "problem " << i;
    ASSERT_EQ(r.trajectory.front().t_s, 0.0);
    ASSERT_NEAR(r.trajectory.back().t_s, r.t_g_s, 1e-9);
    if (mode == tiji::TimeMode::kFixed) {
      ASSERT_NEAR(r.t_g_s, pb.t_g_s, 1e-12) << "fixed t_g must not move";
    }
    if (r.success) {
      ++successes;
      expect_within_tolerances(r.final_state, pb.goal);
      EXPECT_LE(r.cost, solver.params().epsilon);
    } else {
      EXPECT_GT(r.cost, solver.params().epsilon);
    }
  }
  // Measured: 2000/2000 for both modes with these seeds; a local method may miss a few.
  EXPECT_GE(successes, kProblems * 99 / 100) << successes << " / " << kProblems;
}

}  // namespace

TEST(Tiji, ReachableGoalsFixedTime) { run_reachable(tiji::TimeMode::kFixed, 1); }

TEST(Tiji, ReachableGoalsFreeTime) { run_reachable(tiji::TimeMode::kFree, 2); }

// Unreachable: 100 m in a fixed 2 s slot. Tiji reports failure and the best feasible end,
// which is full throttle straight ahead.
TEST(Tiji, UnreachableGoalReturnsClosestFeasibleEnd)
{
  const tiji::Solver solver;
  const auto & car = solver.car();
  const tiji::State s0{0, 0, 0, 0, 5.0};
  const tiji::Problem pb{s0, {100.0, 0.0, 0.0, 0.0, car.v_max_mps}, 2.0, tiji::TimeMode::kFixed};
  const tiji::Result r = solver.solve(pb);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(respects_bounds(r.trajectory, car));
  const double best_x = 5.0 * 2.0 + 0.5 * car.a_max_mps2 * 4.0;  // full throttle, v_max not hit
  EXPECT_GT(r.final_state.x_m, 0.99 * best_x);
  EXPECT_NEAR(r.final_state.y_m, 0.0, 0.1);
}

// Property over random unreachable goals (beyond full-throttle reach in the fixed slot):
// success is false, the trajectory is feasible, and it ends no farther than the initial guess.
TEST(Tiji, RandomUnreachableGoalsFail)
{
  const tiji::Solver solver;
  const auto & car = solver.car();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const double v0 = u(rng) * car.v_max_mps;
    const double T = 1.0 + 3.0 * u(rng);
    const double reach = v0 * T + 0.5 * car.a_max_mps2 * T * T;
    const double d = reach * (1.2 + u(rng));
    const double bearing = (2 * u(rng) - 1) * 0.5;
    const tiji::Problem pb{{0, 0, 0, 0, v0},
                           {d * std::cos(bearing), d * std::sin(bearing), bearing, 0.0,
                            u(rng) * car.v_max_mps},
                           T, tiji::TimeMode::kFixed};
    const tiji::Result r = solver.solve(pb);
    ASSERT_FALSE(r.success);
    ASSERT_TRUE(respects_bounds(r.trajectory, car));
    const tiji::Trajectory guess = solver.rollout(pb.start, solver.initial_guess(pb), T);
    const tiji::Weights w = solver.default_weights();
    ASSERT_LE(r.cost, solver.cost(guess.back().state, pb.goal, w) + 1e-9);
    ASSERT_NEAR(r.cost, solver.cost(r.final_state, pb.goal, w), 1e-9);
  }
}

// The planned end state (RK4, dt = 0.05 s) against a re-simulation of the sampled controls
// with 50 RK4 sub-steps per sample: measured worst error ~1e-6 m, asserted at 1e-3 m.
TEST(Tiji, PlannedMatchesResimulated)
{
  const tiji::Solver solver;
  std::mt19937 rng(9);
  double worst = 0.0;
  for (int i = 0; i < 300; ++i) {
    const tiji::Problem pb = tiji::testing::reachable_problem(rng, solver, tiji::TimeMode::kFixed);
    const tiji::Result r = solver.solve(pb);
    const kin::State re = kin::resimulate(r.trajectory, 50, solver.car());
    worst = std::max(worst, std::hypot(re.x_m - r.final_state.x_m, re.y_m - r.final_state.y_m));
    ASSERT_NEAR(re.theta_rad, r.final_state.theta_rad, 1e-4);
    ASSERT_NEAR(re.v_mps, r.final_state.v_mps, 1e-9);
  }
  std::printf("planned vs re-simulated (50 sub-steps): worst end position error %.3g m\n", worst);
  EXPECT_LT(worst, 1e-3);
}

TEST(Tiji, FreeTimeOptimisesGoalTime)
{
  const tiji::Solver solver;
  // 30 m straight from 10 m/s to 10 m/s cannot be done in the estimated 2.2 s (it would need a
  // mean of 13.6 m/s, so a peak above v_max): t_g must grow. It is not unique (any t_g from
  // about 2.5 s up works); the minimum-norm correction moves it as little as it can.
  const tiji::Problem pb{{0, 0, 0, 0, 10.0}, {30.0, 0, 0, 0, 10.0}, 2.2, tiji::TimeMode::kFree};
  const tiji::Result r = solver.solve(pb);
  ASSERT_TRUE(r.success);
  EXPECT_GT(r.t_g_s, 2.4);
  EXPECT_LT(r.t_g_s, 3.5);
}

TEST(Tiji, StopAndGo)
{
  const tiji::Solver solver;
  const tiji::Problem stop{{0, 0, 0, 0, 8.0}, {20.0, 0, 0, 0, 0.0}, 5.0, tiji::TimeMode::kFree};
  const tiji::Result a = solver.solve(stop);
  ASSERT_TRUE(a.success);
  EXPECT_NEAR(a.final_state.v_mps, 0.0, 0.1);
  const tiji::Problem go{{0, 0, 0, 0, 0.0}, {15.0, 0, 0, 0, 6.0}, 5.0, tiji::TimeMode::kFree};
  const tiji::Result b = solver.solve(go);
  ASSERT_TRUE(b.success);
  for (const auto & s : b.trajectory) {
    EXPECT_GE(s.state.v_mps, 0.0);
  }
}
