#ifndef COOPNAV__TIJI__TIJI_HPP_
#define COOPNAV__TIJI__TIJI_HPP_

#include <Eigen/Core>

#include "coopnav/kinematics/car_model.hpp"
#include "coopnav/tiji/params.hpp"

namespace coopnav::tiji
{

using kinematics::Control;
using kinematics::State;
using kinematics::Trajectory;

/// p = (alpha1, beta1, gamma1, alpha2, beta2, gamma2) of eq 5.16-5.17:
/// zeta(t) = alpha1 + 2 beta1 t + 3 gamma1 t^2,  a(t) = alpha2 + 2 beta2 t + 3 gamma2 t^2.
using Coefficients = Eigen::Matrix<double, 6, 1>;

/// Whether t_g is a free parameter (MDL, eq 5.19-5.20) or imposed (CDL slot, eq 5.12-5.13).
enum class TimeMode : int
{
  kFree = 0,
  kFixed = 1,
};

/// \brief One Tiji problem: reach `goal` from `start` at t_g.
struct Problem
{
  State start;
  State goal;
  double t_g_s{1.0};               ///< goal time (initial guess when mode == kFree) [s]
  TimeMode mode{TimeMode::kFree};
};

/// Per-feature weights of J (eq 5.11), in the order x, y, theta, phi, v.
using Weights = Eigen::Matrix<double, 5, 1>;

/// \brief What Tiji returns. The trajectory is always feasible (every bound holds at every
/// step); when success is false it is the best one found, i.e. the one ending closest to the
/// goal in the sense of J.
struct Result
{
  bool success{false};       ///< J <= epsilon
  Coefficients p{Coefficients::Zero()};
  double t_g_s{0.0};         ///< final goal time (optimised in kFree mode) [s]
  double cost{0.0};          ///< J = sqrt(sum lambda_j ds_j^2) at the end
  int iterations{0};         ///< corrections attempted
  State final_state;         ///< s_f
  Trajectory trajectory;     ///< samples every dt (step = t_g / ceil(t_g / dt)), bounded controls
};

/// \brief Tiji, the variational trajectory generator of the MDL (thesis §5.2.2, Algorithm 1,
/// after Fraichard et al. [DFMG09]).
///
/// Each iteration integrates the bounded polynomial control (a, then v, then zeta, then phi
/// truncated, the control re-derived where a state bound clipped it), measures J, and applies
/// dp = tau * pinv(W^1/2 ds_f/dp) * W^1/2 (s_g - s_f) with an analytic sensitivity of the
/// bounded rollout and backtracking on tau until J decreases. Deterministic; no allocation
/// besides the returned trajectory; const methods are thread-safe.
class Solver
{
public:
  explicit Solver(kinematics::CarParams car = {}, Params params = {});

  /// Runs Algorithm 1 from InitialGuess (a cubic-curvature path with a smooth speed profile).
  /// In kFree mode a failed run is restarted from t_g x {1.3, 0.8, 1.7}; the best is returned.
  Result solve(const Problem & problem) const;
  /// Same with explicit weights (DL-Tiji relaxes v and phi at split states).
  Result solve(const Problem & problem, const Weights & weights) const;
  /// One run of Algorithm 1 from the given coefficients (warm start, e.g. the previous plan).
  Result solve_from(const Problem & problem, const Coefficients & p0, const Weights & weights) const;

  /// InitialGuess(s0, sg, tg) of Algorithm 1.
  Coefficients initial_guess(const Problem & problem) const;

  /// Integrates the bounded control of p over [0, t_g] and returns the samples.
  Trajectory rollout(const State & start, const Coefficients & p, double t_g_s) const;

  /// J for a final state (eq 5.11, not squared), heading error wrapped to (-pi, pi].
  double cost(const State & final_state, const State & goal, const Weights & weights) const;

  Weights default_weights() const;
  const kinematics::CarParams & car() const { return car_; }
  const Params & params() const { return params_; }

private:
  kinematics::CarParams car_;
  Params params_;
};

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__TIJI_HPP_
