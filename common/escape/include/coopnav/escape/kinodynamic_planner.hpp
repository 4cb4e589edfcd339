#ifndef COOPNAV__ESCAPE__KINODYNAMIC_PLANNER_HPP_
#define COOPNAV__ESCAPE__KINODYNAMIC_PLANNER_HPP_

#include <functional>

#include "coopnav/kinematics/car_model.hpp"
#include "coopnav/kinematics/car_params.hpp"

namespace coopnav::escape
{

/// Which OMPL control planner to run.
enum class PlannerType : int
{
  kRrt = 0,  ///< ompl::control::RRT: fastest to a first solution (thesis Alg. 5)
  kSst = 1,  ///< ompl::control::SST: asymptotically near-optimal, slower to a first solution
};

/// \brief Tuning of the kinodynamic planner. YAML keys `escape.*` (same names).
struct EscapeParams
{
  PlannerType planner{PlannerType::kRrt};
  double solve_time_s{0.05};         ///< wall-clock budget of one solve (OMPL's termination) [s]
  double propagation_step_s{0.1};    ///< OMPL propagation step; also the validity-check period [s]
  int min_control_steps{1};          ///< shortest control duration, in propagation steps
  int max_control_steps{10};         ///< longest control duration, in propagation steps
  int integration_substeps{2};       ///< RK4 steps per propagation step
  double goal_bias{0.1};             ///< probability of sampling the goal
  /// Controls drawn per tree extension, the one that lands closest to the sampled state kept
  /// (OMPL's SimpleDirectedControlSampler k; 1 = OMPL's default of one random control).
  int control_samples{1};
  double goal_position_tolerance_m{0.5};
  double goal_heading_tolerance_rad{0.1};
  double goal_speed_tolerance_mps{1.0};
};

/// \brief An escape problem: start, goal, workspace box and the obstacle test.
struct EscapeProblem
{
  kinematics::State start;
  kinematics::State goal;     ///< phi of the goal is not constrained
  /// The goal region reaches this far beyond `goal` along the goal's heading [m]: an escape
  /// back onto a lane may end anywhere on that stretch of it (0 = around `goal` only). A
  /// stretch rather than a point is what makes the RRT find escapes within its budget
  /// (bench_escape, 200 cases, 200 ms: 27.5 % -> 99 %; docs/PERFORMANCE.md).
  double goal_along_m{0.0};
  double x_min_m{-50.0};
  double x_max_m{50.0};
  double y_min_m{-50.0};
  double y_max_m{50.0};
  /// True if the car with its rear axle at (x, y) and heading theta is collision free
  /// (footprint against the occupancy grid, the lane, ...). Called from the solving thread only.
  std::function<bool(double x_m, double y_m, double theta_rad)> is_valid;
};

/// \brief What the planner returns. The trajectory is re-simulated with the very propagation the
/// planner used, so its controls are the applied (bounded) ones.
struct EscapeResult
{
  bool success{false};        ///< an exact solution (goal region reached) within the budget
  bool approximate{false};    ///< only an approximate solution was found (closest end returned)
  double goal_distance{0.0};  ///< normalised distance to the goal region (<= 1 inside)
  kinematics::Trajectory trajectory;
};

/// \brief Kinodynamic planner for the car-like model of kinematics (same bounds, same RK4
/// propagation), built on OMPL's control layer (thesis §5.5, Algorithm 5: RRT in the SDL).
///
/// State space (x, y, theta) x (phi, v), theta unwrapped within half a turn of the start heading,
/// phi in [-phi_max, phi_max] and v in [0, v_max];
/// control space (a, zeta) in [-a_max, a_max] x [-zeta_max, zeta_max]; the control is passed
/// through kinematics::admissible_control at every propagation step, so every bound holds at
/// every step. The budget is wall-clock (OMPL's timed termination): the one place in coopnav
/// where a planner reads the clock, so results vary slightly between runs and machines.
/// Seeding: OMPL uses a process-wide RNG; call set_seed() once, before the first solve, for
/// repeatable runs. Not thread-safe across concurrent solve() calls on one object.
class KinodynamicPlanner
{
public:
  explicit KinodynamicPlanner(kinematics::CarParams car = {}, EscapeParams params = {});

  EscapeResult solve(const EscapeProblem & problem) const;

  /// Seeds OMPL's process-wide RNG. Only effective before OMPL draws its first random number.
  static void set_seed(unsigned long seed);

  const kinematics::CarParams & car() const { return car_; }
  const EscapeParams & params() const { return params_; }

private:
  kinematics::CarParams car_;
  EscapeParams params_;
};

}  // namespace coopnav::escape

#endif  // COOPNAV__ESCAPE__KINODYNAMIC_PLANNER_HPP_
