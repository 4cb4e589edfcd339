#ifndef COOPNAV__TIJI__SETUP_HPP_
#define COOPNAV__TIJI__SETUP_HPP_

#include <limits>

#include "coopnav/kinematics/car_params.hpp"
#include "coopnav/tiji/corridor.hpp"
#include "coopnav/tiji/dl_tiji.hpp"
#include "coopnav/tiji/local_planner.hpp"
#include "coopnav/tiji/params.hpp"
#include "coopnav/tiji/tiji.hpp"

namespace coopnav::tiji
{

/// \brief A local plan: the problem that was posed and DL-Tiji's answer.
struct Plan
{
  LocalProblem local;
  DlResult result;

  bool success() const { return result.success; }
  const Trajectory & trajectory() const { return result.trajectory; }
};

/// \brief Facade in the spirit of OMPL's SimpleSetup: car model, bounds, Tiji and DL-Tiji wired
/// together for one itinerary, with defaults, so that a caller needs three lines:
/// \code
///   tiji::Setup setup(tiji::Corridor(points, 3.5));
///   const tiji::Plan plan = setup.plan_free(current_state);          // MDL, every replanning period
///   if (plan.success()) { execute(plan.trajectory()); }
/// \endcode
/// Immutable once built; const methods are thread-safe.
class Setup
{
public:
  explicit Setup(Corridor corridor, kinematics::CarParams car = {}, Params params = {});

  /// MDL free driving: goal horizon_m ahead, v_g = v_max (capped), t_g optimised.
  /// `s_hint_m`: the car's progress along the corridor (see make_free_problem); NaN = unknown.
  /// `v_cap_mps`: a further cap on v_g (see make_free_problem), e.g. the speed laws' target.
  Plan plan_free(const State & current,
                 double s_hint_m = std::numeric_limits<double>::quiet_NaN(),
                 double v_cap_mps = std::numeric_limits<double>::infinity()) const;
  /// CDL coordination slot: reach arc length s_target_m at t_g_s (fixed) with speed v_g_mps.
  Plan plan_fixed(const State & current, double s_target_m, double t_g_s, double v_g_mps,
                  double s_hint_m = std::numeric_limits<double>::quiet_NaN()) const;
  /// DL-Tiji on an explicit problem along this corridor.
  DlResult solve(const Problem & problem) const;

  const Corridor & corridor() const { return corridor_; }
  const Solver & solver() const { return dl_.solver(); }
  const DlSolver & dl_solver() const { return dl_; }
  const kinematics::CarParams & car() const { return dl_.solver().car(); }
  const Params & params() const { return dl_.solver().params(); }

private:
  Corridor corridor_;
  DlSolver dl_;
};

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__SETUP_HPP_
