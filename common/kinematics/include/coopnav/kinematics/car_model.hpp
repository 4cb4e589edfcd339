#ifndef COOPNAV__KINEMATICS__CAR_MODEL_HPP_
#define COOPNAV__KINEMATICS__CAR_MODEL_HPP_

#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/kinematics/car_params.hpp"

namespace coopnav::kinematics
{

/// \brief State s = (x, y, theta, phi, v) of the car-like model (thesis eq 5.14).
/// The reference point (x, y) is the middle of the rear axle.
struct State
{
  double x_m{0.0};        ///< rear-axle position, map frame [m]
  double y_m{0.0};        ///< rear-axle position, map frame [m]
  double theta_rad{0.0};  ///< heading, counter-clockwise from +x [rad]
  double phi_rad{0.0};    ///< steering angle of the front wheels [rad]
  double v_mps{0.0};      ///< forward speed [m/s]

  core::Vec2 position() const { return {x_m, y_m}; }
};

/// \brief Control u = (a, zeta): longitudinal acceleration and steering rate.
struct Control
{
  double a_mps2{0.0};       ///< acceleration [m/s^2]
  double zeta_radps{0.0};   ///< steering rate [rad/s]
};

/// \brief One sample of a trajectory: the control applied on [t, t + dt) from `state`.
struct TrajectorySample
{
  double t_s{0.0};   ///< time since the trajectory start [s]
  State state;       ///< state at t
  Control control;   ///< control held from t to the next sample (the last sample's is zero)
};

/// A time-ordered list of samples; controls are held constant between samples (zero-order hold).
using Trajectory = std::vector<TrajectorySample>;

/// \brief Right-hand side of eq 5.14: (v cos th, v sin th, v tan phi / L, zeta, a).
/// Does not apply any bound. Pure; thread-safe.
State derivative(const State & s, const Control & u, const CarParams & car);

/// \brief Clips `desired` so that holding it for `dt_s` from `s` keeps every bound (eq 5.21-5.24).
///
/// First |a| <= a_max and |zeta| <= zeta_max (truncation of the control); then, if the held
/// control would take v out of [0, v_max] or phi out of [-phi_max, phi_max] within the step,
/// the control is re-derived as the one that lands exactly on the bound at the end of the step
/// (a = (v_bound - v) / dt), which never exceeds the truncated magnitude. A state already outside
/// a bound is driven back at full rate. Since v and phi are linear in time under a held control,
/// they stay inside their bounds during the whole step, not only at its ends.
Control admissible_control(const State & s, const Control & desired, double dt_s,
                           const CarParams & car);

/// \brief Which bound shaped one component of an admissible control.
enum class Clip : int
{
  kNone = 0,   ///< the desired control was used as is
  kRate = 1,   ///< truncated to +-a_max or +-zeta_max (eq 5.21)
  kState = 2,  ///< re-derived so v or phi lands on its bound (eq 5.23-5.24)
};

/// \brief admissible_control() that also reports which bound acted on a and on zeta
/// (used for the sensitivity of the bounded rollout: a clipped component no longer depends
/// on the parameters that produced the desired value).
Control admissible_control(const State & s, const Control & desired, double dt_s,
                           const CarParams & car, Clip & a_clip, Clip & zeta_clip);

/// \brief One classical Runge-Kutta 4 step of eq 5.14 with `u` held for `dt_s`.
/// v and phi are integrated exactly (they are linear in t); x, y, theta with O(dt^4) local error.
/// The control is used as given: call admissible_control() first to stay within bounds.
State step_rk4(const State & s, const Control & u, double dt_s, const CarParams & car);

/// \brief Integrates `u` held for `duration_s` with `substeps` RK4 steps (no bounding).
State integrate(const State & s, const Control & u, double duration_s, int substeps,
                const CarParams & car);

/// \brief Re-simulates a trajectory's controls from its first state, holding each control
/// until the next sample and using `substeps` RK4 steps per interval. Returns the end state.
/// Used to check that a planned trajectory is what the vehicle would actually do.
State resimulate(const Trajectory & trajectory, int substeps, const CarParams & car);

/// \brief The turn the car still makes while its steering is centred at full rate, at constant
/// speed: (v / (L zeta_max)) * -ln cos(phi), signed like phi [rad]. A state handed from one
/// planner to another with its steering far over keeps turning this far whatever the next one
/// does (7.5 m/s with 0.4 rad: 0.41 rad more).
double heading_change_to_centre_steering_rad(const State & s, const CarParams & car);

/// \brief True when s and u respect every bound of eq 5.15 up to `tolerance` (absolute).
bool within_bounds(const State & s, const Control & u, const CarParams & car,
                   double tolerance = 1e-9);

}  // namespace coopnav::kinematics

#endif  // COOPNAV__KINEMATICS__CAR_MODEL_HPP_
