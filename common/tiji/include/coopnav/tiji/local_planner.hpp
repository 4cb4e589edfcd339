#ifndef COOPNAV__TIJI__LOCAL_PLANNER_HPP_
#define COOPNAV__TIJI__LOCAL_PLANNER_HPP_

#include <limits>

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
/// `s_hint_m` is where the car believes it is along the corridor (its progress): the current
/// state is projected within 15 m of it, because an itinerary can pass the same place twice
/// (out and back along one street). NaN: projection on the whole corridor.
/// `v_cap_mps` caps v_g further (a caller's safety layer, e.g. the vehicle's speed laws: the
/// plan never aims faster than they allow). The cap is applied before the braking floor, so
/// v_g may still exceed it when a_plan_fraction * a_max cannot brake down to it over delta
/// (the problem stays solvable; the caller brakes harder itself).
LocalProblem make_free_problem(const Corridor & corridor, const State & current,
                               const kinematics::CarParams & car, const Params & params,
                               double s_hint_m = std::numeric_limits<double>::quiet_NaN(),
                               double v_cap_mps = std::numeric_limits<double>::infinity());

/// \brief CDL goal (thesis §5.4.4): reach arc length `s_target_m` (the conflict region entry
/// x1) at exactly `t_g_s` with the slot speed `v_g_mps`; heading and phi from the itinerary,
/// mode kFixed (t_g is not optimised, eq 5.12-5.13).
LocalProblem make_fixed_problem(const Corridor & corridor, const State & current,
                                double s_target_m, double t_g_s, double v_g_mps,
                                const kinematics::CarParams & car,
                                double s_hint_m = std::numeric_limits<double>::quiet_NaN());

/// Arc length of the current state: projection within 15 m of s_hint_m, or on the whole
/// corridor when the hint is NaN.
double progress_on(const Corridor & corridor, const State & current, double s_hint_m);

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__LOCAL_PLANNER_HPP_
