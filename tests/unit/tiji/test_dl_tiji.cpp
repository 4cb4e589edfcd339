#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "coopnav/core/angles.hpp"
#include "coopnav/tiji/corridor_builder.hpp"
#include "coopnav/tiji/dl_tiji.hpp"
#include "coopnav/tiji/setup.hpp"
#include "corridor_check.hpp"

namespace tiji = coopnav::tiji;
using coopnav::tiji::testing::footprint_stays_inside;
using coopnav::tiji::testing::Sweep;
using coopnav::tiji::testing::sweep;
namespace kin = coopnav::kinematics;
using coopnav::core::kPi;

namespace
{

// 20 m straight, 90-degree left turn of radius 10 m, 25 m straight; lane 3.5 m.
tiji::Corridor turn_corridor()
{
  return tiji::build_corridor({}, {{20, 0}, {kPi / 2 * 10, 0.1}, {25, 0}}, 3.5);
}

// S-curve: 60 degrees left then 60 degrees right, radius 12 m.
tiji::Corridor s_curve_corridor()
{
  return tiji::build_corridor(
    {}, {{10, 0}, {kPi / 3 * 12, 1.0 / 12}, {kPi / 3 * 12, -1.0 / 12}, {20, 0}}, 3.5);
}

}  // namespace

TEST(DlTiji, NinetyDegreeTurnStaysInLane)
{
  const Sweep r = sweep(tiji::Setup(turn_corridor()));
  std::printf("90-degree turn: %d/%d plans succeeded, %d needed a split\n", r.successes, r.plans,
              r.split);
  EXPECT_GE(r.successes, r.plans * 95 / 100);
  EXPECT_GT(r.split, 0) << "the turn must need splitting at least once";
}

TEST(DlTiji, SCurveStaysInLane)
{
  const Sweep r = sweep(tiji::Setup(s_curve_corridor()));
  std::printf("S-curve: %d/%d plans succeeded, %d needed a split\n", r.successes, r.plans, r.split);
  EXPECT_GE(r.successes, r.plans * 95 / 100);
  EXPECT_GT(r.split, 0);
}

// A stretch across the whole turn: plain Tiji cuts the corner and leaves the lane, DL-Tiji splits.
TEST(DlTiji, SplitsWhenTijiLeavesTheRoad)
{
  const tiji::Corridor c = turn_corridor();
  const tiji::Solver solver;
  const tiji::DlSolver dl(solver);
  const double s0 = 15.0;
  const double sg = 15.0 + 28.0;
  const auto p0 = c.position(s0);
  const auto pg = c.position(sg);
  const tiji::Problem pb{{p0.x(), p0.y(), c.heading_rad(s0), 0.0, 5.0},
                         {pg.x(), pg.y(), c.heading_rad(sg), 0.0, 5.0},
                         28.0 / 5.0,
                         tiji::TimeMode::kFree};
  const tiji::Result plain = solver.solve(pb);
  ASSERT_TRUE(plain.success);
  EXPECT_FALSE(tiji::inside_corridor(plain.trajectory, c, kin::Footprint::from(solver.car()), s0, 0.0));
  const tiji::DlResult r = dl.solve(pb, c);
  ASSERT_TRUE(r.success);
  EXPECT_GT(r.n_used, 1);
  EXPECT_GE(r.pieces.size(), 2u);
  EXPECT_TRUE(footprint_stays_inside(r.trajectory, c, solver.car()));
  // Pieces are chained: each starts where the previous one ended.
  for (std::size_t i = 1; i < r.pieces.size(); ++i) {
    EXPECT_NEAR(r.pieces[i].start.x_m, r.pieces[i - 1].result.final_state.x_m, 1e-12);
    EXPECT_NEAR(r.pieces[i].t_offset_s,
                r.pieces[i - 1].t_offset_s + r.pieces[i - 1].result.t_g_s, 1e-9);
  }
}

// CDL slot through the turn: fixed t_g is met exactly, speed and position within tolerance.
TEST(DlTiji, FixedTimeSlotThroughTheTurn)
{
  const tiji::Corridor c = turn_corridor();
  const tiji::Setup setup(c);
  int ok = 0;
  int total = 0;
  for (double s0 = 5.0; s0 <= 25.0; s0 += 5.0) {
    for (double v_slot : {3.0, 4.0, 5.0}) {
      const auto p = c.position(s0);
      const tiji::State st{p.x(), p.y(), c.heading_rad(s0),
                           std::atan(setup.car().wheelbase_m * c.curvature_1pm(s0)), 4.0};
      const double s_target = s0 + 20.0;
      const double t_g = 20.0 / (0.5 * (4.0 + v_slot));
      const tiji::Plan plan = setup.plan_fixed(st, s_target, t_g, v_slot);
      ++total;
      EXPECT_NEAR(plan.trajectory().back().t_s, t_g, 1e-9);
      if (plan.success()) {
        ++ok;
        const auto goal = c.position(s_target);
        EXPECT_NEAR(plan.result.final_state.x_m, goal.x(), 0.1);
        EXPECT_NEAR(plan.result.final_state.y_m, goal.y(), 0.1);
        EXPECT_NEAR(plan.result.final_state.v_mps, v_slot, 0.1);
        EXPECT_TRUE(footprint_stays_inside(plan.trajectory(), c, setup.car()));
      }
    }
  }
  std::printf("fixed-t_g slots through the turn: %d/%d\n", ok, total);
  EXPECT_GE(ok, total * 9 / 10);
}
