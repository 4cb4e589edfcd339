#include "coopnav/tiji/setup.hpp"

namespace coopnav::tiji
{

Setup::Setup(Corridor corridor, kinematics::CarParams car, Params params)
: corridor_(std::move(corridor)), dl_(Solver(car, params))
{
}

Plan Setup::plan_free(const State & current, double s_hint_m, double v_cap_mps) const
{
  Plan plan;
  plan.local = make_free_problem(corridor_, current, car(), params(), s_hint_m, v_cap_mps);
  plan.result = dl_.solve(plan.local.problem, corridor_, plan.local.s_start_m, plan.local.s_goal_m);
  return plan;
}

Plan Setup::plan_fixed(const State & current, double s_target_m, double t_g_s,
                       double v_g_mps, double s_hint_m) const
{
  Plan plan;
  plan.local = make_fixed_problem(corridor_, current, s_target_m, t_g_s, v_g_mps, car(), s_hint_m);
  plan.result = dl_.solve(plan.local.problem, corridor_, plan.local.s_start_m, plan.local.s_goal_m);
  return plan;
}

DlResult Setup::solve(const Problem & problem) const { return dl_.solve(problem, corridor_); }

}  // namespace coopnav::tiji
