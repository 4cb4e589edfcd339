#ifndef COOPNAV__TESTS__TIJI__CORRIDOR_CHECK_HPP_
#define COOPNAV__TESTS__TIJI__CORRIDOR_CHECK_HPP_

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "coopnav/kinematics/car_model.hpp"
#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/tiji/dl_tiji.hpp"
#include "coopnav/tiji/setup.hpp"

namespace coopnav::tiji::testing
{

/// Independent check, denser than the library's: every interval re-simulated with 5 sub-steps,
/// 9 points per long side, projection on the whole corridor (no search window: the library's
/// hint-based search is what is checked) unless [s_lo, s_hi] narrows it for long corridors.
inline bool footprint_stays_inside(const kinematics::Trajectory & tr, const Corridor & c,
                                   const kinematics::CarParams & car, double s_lo_m = -1e18,
                                   double s_hi_m = 1e18)
{
  auto inside = [&](const kinematics::State & s) {
    const core::Vec2 f{std::cos(s.theta_rad), std::sin(s.theta_rad)};
    const core::Vec2 l{-f.y(), f.x()};
    for (int k = 0; k < 9; ++k) {
      const double along = -car.rear_axle_offset_m + car.length_m * k / 8.0;
      for (const double side : {-0.5 * car.width_m, 0.5 * car.width_m}) {
        const auto pr = c.project(s.position() + along * f + side * l, s_lo_m, s_hi_m);
        if (std::abs(pr.lateral_m) > 0.5 * c.lane_width_m(pr.s_m) + 0.02) {
          return false;
        }
      }
    }
    return true;
  };
  for (std::size_t i = 0; i + 1 < tr.size(); ++i) {
    kinematics::State s = tr[i].state;
    const double h = (tr[i + 1].t_s - tr[i].t_s) / 5.0;
    for (int k = 0; k < 5; ++k) {
      if (!inside(s)) {
        return false;
      }
      s = kinematics::step_rk4(s, tr[i].control, h, car);
    }
  }
  return inside(tr.back().state);
}

struct Sweep
{
  int plans{0};
  int successes{0};
  int split{0};
};

/// MDL sweep over [s_from, s_to) of the setup's corridor: start on the centreline every
/// `step_m` at several speeds, phi matching the lane curvature, speed not above the
/// lateral-acceleration limit (what the MDL itself would drive). Every plan must keep every
/// bound and report inside_corridor truthfully; every successful plan must stay in the lane
/// (checked independently) with J <= epsilon.
inline Sweep sweep(const Setup & setup, double s_from_m = 0.0, double s_to_m = 1e18,
                   double step_m = 2.5)
{
  const Corridor & c = setup.corridor();
  const auto & car = setup.car();
  Sweep out;
  for (double s0 = s_from_m; s0 < std::min(s_to_m, c.length_m() - 10.0); s0 += step_m) {
    const double kappa = c.max_abs_curvature_1pm(s0 - 3.0, s0 + 3.0);
    const double v_cap =
      kappa > 1e-6 ? std::sqrt(setup.params().a_lat_max_mps2 / kappa) : car.v_max_mps;
    for (double v0 : {0.0, 2.0, 4.0, 6.0, 8.0}) {
      if (v0 > v_cap + 1e-9) {
        continue;
      }
      const auto p = c.position(s0);
      const State st{p.x(), p.y(), c.heading_rad(s0),
                     std::atan(car.wheelbase_m * c.curvature_1pm(s0)), v0};
      const Plan plan = setup.plan_free(st, s0);
      ++out.plans;
      EXPECT_EQ(plan.result.inside_corridor,
                inside_corridor(plan.trajectory(), c, kinematics::Footprint::from(car),
                                plan.local.s_start_m, setup.params().lane_margin_m));
      for (const auto & smp : plan.trajectory()) {
        EXPECT_TRUE(kinematics::within_bounds(smp.state, smp.control, car, 1e-9));
      }
      if (plan.success()) {
        ++out.successes;
        EXPECT_TRUE(footprint_stays_inside(plan.trajectory(), c, car, s0 - 20.0,
                                           plan.local.s_goal_m + 20.0))
          << "s0=" << s0 << " v0=" << v0;
        EXPECT_LE(plan.result.cost, setup.params().epsilon);
        out.split += plan.result.n_used > 1 ? 1 : 0;
      }
    }
  }
  return out;
}

}  // namespace coopnav::tiji::testing

#endif  // COOPNAV__TESTS__TIJI__CORRIDOR_CHECK_HPP_
