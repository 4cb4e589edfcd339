#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "coopnav/tiji/corridor_builder.hpp"
#include "coopnav/tiji/setup.hpp"

namespace tiji = coopnav::tiji;

// The facade in three lines, free driving and a CDL slot.
TEST(Setup, ThreeLines)
{
  tiji::Setup setup(tiji::build_corridor({}, {{200, 0}}, 3.5));
  const tiji::Plan plan = setup.plan_free({0, 0, 0, 0, 8.0});
  ASSERT_TRUE(plan.success());

  EXPECT_NEAR(plan.local.s_goal_m, setup.params().horizon_m, 1e-9);
  // v_g = v_max capped by what a_plan_fraction * a_max reaches over the horizon (12 m/s here).
  const double a_plan = setup.params().a_plan_fraction * setup.car().a_max_mps2;
  EXPECT_NEAR(plan.local.problem.goal.v_mps,
              std::min(setup.car().v_max_mps, std::sqrt(64.0 + 2.0 * a_plan * 25.0)), 1e-9);
  const tiji::Plan far = setup.plan_free({0, 0, 0, 0, 13.0});
  EXPECT_NEAR(far.local.problem.goal.v_mps, setup.car().v_max_mps, 1e-9);
  EXPECT_EQ(plan.local.problem.mode, tiji::TimeMode::kFree);
  EXPECT_GT(plan.trajectory().size(), 2u);

  const tiji::Plan slot = setup.plan_fixed({0, 0, 0, 0, 8.0}, 30.0, 4.5, 5.0);
  ASSERT_TRUE(slot.success());
  EXPECT_NEAR(slot.trajectory().back().t_s, 4.5, 1e-9);
  EXPECT_NEAR(slot.result.final_state.x_m, 30.0, 0.1);
  EXPECT_NEAR(slot.result.final_state.v_mps, 5.0, 0.1);
}

// A caller's speed law caps the goal speed; the plan then reaches the capped speed. Where
// a_plan cannot brake down to the cap over the horizon, v_g is what it can brake to.
TEST(Setup, GoalSpeedCap)
{
  tiji::Setup setup(tiji::build_corridor({}, {{200, 0}}, 3.5));
  const tiji::Plan capped = setup.plan_free({0, 0, 0, 0, 4.0}, 0.0, 6.0);
  ASSERT_TRUE(capped.success());
  EXPECT_NEAR(capped.local.problem.goal.v_mps, 6.0, 1e-12);
  EXPECT_NEAR(capped.result.final_state.v_mps, 6.0, 0.1);
  for (const auto & sample : capped.trajectory()) {
    EXPECT_LE(sample.state.v_mps, 6.0 + 0.1);
  }
  // No cap (infinite or NaN) is the plain MDL goal.
  const tiji::Plan plain = setup.plan_free({0, 0, 0, 0, 4.0}, 0.0);
  EXPECT_GT(plain.local.problem.goal.v_mps, 6.0);
  EXPECT_DOUBLE_EQ(setup.plan_free({0, 0, 0, 0, 4.0}, 0.0, std::nan("")).local.problem.goal.v_mps,
                   plain.local.problem.goal.v_mps);
  // Cap 0 from 9 m/s: a_plan = 1.6 m/s^2 over 25 m brakes to sqrt(81 - 80) = 1 m/s at best.
  const tiji::Plan stop = setup.plan_free({0, 0, 0, 0, 9.0}, 0.0, 0.0);
  EXPECT_NEAR(stop.local.problem.goal.v_mps, 1.0, 1e-9);
  // A negative cap is a cap of 0.
  EXPECT_DOUBLE_EQ(setup.plan_free({0, 0, 0, 0, 9.0}, 0.0, -3.0).local.problem.goal.v_mps, 1.0);
}

TEST(Setup, StopsAtTheEndOfTheItinerary)
{
  tiji::Setup setup(tiji::build_corridor({}, {{20, 0}}, 3.5));
  const tiji::Plan plan = setup.plan_free({0, 0, 0, 0, 6.0});
  EXPECT_NEAR(plan.local.problem.goal.v_mps, 0.0, 1e-12);
  ASSERT_TRUE(plan.success());
  EXPECT_NEAR(plan.result.final_state.x_m, 20.0, 0.1);
}
