#ifndef COOPNAV__TIJI__LOCAL_PLANNER_HPP_
#define COOPNAV__TIJI__LOCAL_PLANNER_HPP_

#include "coopnav/kinematics/car_params.hpp"
#include "coopnav/tiji/corridor.hpp"
#include "coopnav/tiji/params.hpp"
#include "coopnav/tiji/tiji.hpp"

namespace coopnav::tiji
{

/// \brief A local planning problem posed on an itinerary, with where it lies along it.
struct LocalProblem
{
  Problem problem;
  double s_start_m{0.0};  ///< arc length of the current rear-axle position
  double s_goal_m{0.0};   ///< arc length of the goal
};

/// \brief MDL goal selection (thesis §5.2.3, "Computation of the input values s0, sg and tg").
///
/// Goal delta = params.horizon_m ahead of the current arc length (clamped to the corridor end),
/// heading from the itinerary, phi = atan(L kappa) of the itinerary there. v_g = v_max, capped
/// (a deliberate addition to the thesis, so that free driving stays solvable) by the speed
/// reachable over delta with a_plan_fraction * a_max, by sqrt(a_lat_max / |kappa|) over the
/// curvature window around the goal, and set to 0 at the corridor end (stop at the end of the
/// itinerary). t_g from delta = v0 t + a t^2 / 2 with the constant a that takes v0 to v_g
/// (eq 5.18), i.e. t_g = 2 delta / (v0 + v_g); mode kFree so that Tiji optimises it.
LocalProblem make_free_problem(const Corridor & corridor, const State & current,
                               const kinematics::CarParams & car, const Params & params);

/// \brief CDL goal (thesis §5.4.4): reach arc length `s_target_m` (the conflict region entry
/// x1) at exactly `t_g_s` with the slot speed `v_g_mps`; heading and phi from the itinerary,
/// mode kFixed (t_g is not optimised, eq 5.12-5.13).
LocalProblem make_fixed_problem(const Corridor & corridor, const State & current,
                                double s_target_m, double t_g_s, double v_g_mps,
                                const kinematics::CarParams & car);

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__LOCAL_PLANNER_HPP_
