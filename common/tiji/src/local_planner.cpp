#include "coopnav/tiji/local_planner.hpp"

#include <algorithm>
#include <cmath>

namespace coopnav::tiji
{
namespace
{

State state_on(const Corridor & corridor, double s_m, double v_mps,
               const kinematics::CarParams & car)
{
  const core::Vec2 p = corridor.position(s_m);
  const double phi = std::clamp(std::atan(car.wheelbase_m * corridor.curvature_1pm(s_m)),
                                -car.phi_max_rad, car.phi_max_rad);
  return State{p.x(), p.y(), corridor.heading_rad(s_m), phi, v_mps};
}

}  // namespace

double progress_on(const Corridor & corridor, const State & current, double s_hint_m)
{
  if (std::isnan(s_hint_m)) {
    return corridor.project(current.position()).s_m;
  }
  return corridor.project(current.position(), s_hint_m - 15.0, s_hint_m + 15.0).s_m;
}

LocalProblem make_free_problem(const Corridor & corridor, const State & current,
                               const kinematics::CarParams & car, const Params & params,
                               double s_hint_m, double v_cap_mps)
{
  LocalProblem lp;
  lp.s_start_m = progress_on(corridor, current, s_hint_m);
  lp.s_goal_m = std::min(lp.s_start_m + params.horizon_m, corridor.length_m());
  const double delta = std::max(lp.s_goal_m - lp.s_start_m, 1e-3);
  const double v0 = std::clamp(current.v_mps, 0.0, car.v_max_mps);
  const double a_plan = params.a_plan_fraction * car.a_max_mps2;

  double v_g = car.v_max_mps;
  v_g = std::min(v_g, std::sqrt(v0 * v0 + 2.0 * a_plan * delta));
  const double kappa = corridor.max_abs_curvature_1pm(lp.s_goal_m - params.curvature_window_m,
                                                      lp.s_goal_m + params.curvature_window_m);
  if (kappa > 1e-6) {
    v_g = std::min(v_g, std::sqrt(params.a_lat_max_mps2 / kappa));
  }
  v_g = std::min(v_g, std::max(v_cap_mps, 0.0));
  if (lp.s_goal_m >= corridor.length_m() - 1e-6) {
    v_g = 0.0;
  }
  // Never ask for more braking than a_plan can give over delta.
  v_g = std::max(v_g, std::sqrt(std::max(0.0, v0 * v0 - 2.0 * a_plan * delta)));

  lp.problem.start = current;
  lp.problem.goal = state_on(corridor, lp.s_goal_m, v_g, car);
  lp.problem.mode = TimeMode::kFree;
  lp.problem.t_g_s = std::clamp(2.0 * delta / std::max(v0 + v_g, 0.1), params.t_g_min_s,
                                params.t_g_max_s);
  return lp;
}

LocalProblem make_fixed_problem(const Corridor & corridor, const State & current,
                                double s_target_m, double t_g_s, double v_g_mps,
                                const kinematics::CarParams & car, double s_hint_m)
{
  LocalProblem lp;
  lp.s_start_m = progress_on(corridor, current, s_hint_m);
  lp.s_goal_m = std::clamp(s_target_m, 0.0, corridor.length_m());
  lp.problem.start = current;
  lp.problem.goal = state_on(corridor, lp.s_goal_m, std::clamp(v_g_mps, 0.0, car.v_max_mps), car);
  lp.problem.t_g_s = t_g_s;
  lp.problem.mode = TimeMode::kFixed;
  return lp;
}

}  // namespace coopnav::tiji
