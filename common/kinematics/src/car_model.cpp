#include "coopnav/kinematics/car_model.hpp"

#include <algorithm>
#include <cmath>

namespace coopnav::kinematics
{
namespace
{

// Re-derives a rate so that `value + rate * dt` stays in [lo, hi]; the rate is already
// truncated to its own bound, and the re-derived one is never larger in magnitude except when
// the value starts outside [lo, hi] (then it is pulled back at `rate_max`).
double bound_rate(double value, double rate, double lo, double hi, double rate_max, double dt,
                  Clip & clip)
{
  if (value > hi) {
    clip = Clip::kState;
    return std::max(-rate_max, (hi - value) / dt);
  }
  if (value < lo) {
    clip = Clip::kState;
    return std::min(rate_max, (lo - value) / dt);
  }
  const double next = value + rate * dt;
  if (next > hi) {
    clip = Clip::kState;
    return (hi - value) / dt;
  }
  if (next < lo) {
    clip = Clip::kState;
    return (lo - value) / dt;
  }
  return rate;
}

double truncate(double rate, double rate_max, Clip & clip)
{
  if (rate > rate_max) {
    clip = Clip::kRate;
    return rate_max;
  }
  if (rate < -rate_max) {
    clip = Clip::kRate;
    return -rate_max;
  }
  clip = Clip::kNone;
  return rate;
}

}  // namespace

State derivative(const State & s, const Control & u, const CarParams & car)
{
  State d;
  d.x_m = s.v_mps * std::cos(s.theta_rad);
  d.y_m = s.v_mps * std::sin(s.theta_rad);
  d.theta_rad = s.v_mps * std::tan(s.phi_rad) / car.wheelbase_m;
  d.phi_rad = u.zeta_radps;
  d.v_mps = u.a_mps2;
  return d;
}

Control admissible_control(const State & s, const Control & desired, double dt_s,
                           const CarParams & car, Clip & a_clip, Clip & zeta_clip)
{
  Control u;
  u.a_mps2 = truncate(desired.a_mps2, car.a_max_mps2, a_clip);
  u.zeta_radps = truncate(desired.zeta_radps, car.zeta_max_radps, zeta_clip);
  if (dt_s <= 0.0) {
    return u;
  }
  u.a_mps2 = bound_rate(s.v_mps, u.a_mps2, 0.0, car.v_max_mps, car.a_max_mps2, dt_s, a_clip);
  u.zeta_radps = bound_rate(s.phi_rad, u.zeta_radps, -car.phi_max_rad, car.phi_max_rad,
                            car.zeta_max_radps, dt_s, zeta_clip);
  return u;
}

Control admissible_control(const State & s, const Control & desired, double dt_s,
                           const CarParams & car)
{
  Clip a_clip = Clip::kNone;
  Clip zeta_clip = Clip::kNone;
  return admissible_control(s, desired, dt_s, car, a_clip, zeta_clip);
}

State step_rk4(const State & s, const Control & u, double dt_s, const CarParams & car)
{
  auto add = [](const State & a, const State & d, double h) {
    return State{a.x_m + h * d.x_m, a.y_m + h * d.y_m, a.theta_rad + h * d.theta_rad,
                 a.phi_rad + h * d.phi_rad, a.v_mps + h * d.v_mps};
  };
  const State k1 = derivative(s, u, car);
  const State k2 = derivative(add(s, k1, 0.5 * dt_s), u, car);
  const State k3 = derivative(add(s, k2, 0.5 * dt_s), u, car);
  const State k4 = derivative(add(s, k3, dt_s), u, car);
  State n;
  const double h6 = dt_s / 6.0;
  n.x_m = s.x_m + h6 * (k1.x_m + 2.0 * k2.x_m + 2.0 * k3.x_m + k4.x_m);
  n.y_m = s.y_m + h6 * (k1.y_m + 2.0 * k2.y_m + 2.0 * k3.y_m + k4.y_m);
  n.theta_rad = s.theta_rad + h6 * (k1.theta_rad + 2.0 * k2.theta_rad + 2.0 * k3.theta_rad +
                                    k4.theta_rad);
  // Exact for a held control; avoids round-off pushing v or phi a hair past a bound.
  n.phi_rad = s.phi_rad + dt_s * u.zeta_radps;
  n.v_mps = s.v_mps + dt_s * u.a_mps2;
  return n;
}

State integrate(const State & s, const Control & u, double duration_s, int substeps,
                const CarParams & car)
{
  State x = s;
  const int n = std::max(1, substeps);
  const double h = duration_s / n;
  for (int i = 0; i < n; ++i) {
    x = step_rk4(x, u, h, car);
  }
  return x;
}

State resimulate(const Trajectory & trajectory, int substeps, const CarParams & car)
{
  if (trajectory.empty()) {
    return State{};
  }
  State x = trajectory.front().state;
  for (std::size_t i = 0; i + 1 < trajectory.size(); ++i) {
    const double dt = trajectory[i + 1].t_s - trajectory[i].t_s;
    x = integrate(x, trajectory[i].control, dt, substeps, car);
  }
  return x;
}

bool within_bounds(const State & s, const Control & u, const CarParams & car, double tolerance)
{
  return s.v_mps >= -tolerance && s.v_mps <= car.v_max_mps + tolerance &&
         std::abs(s.phi_rad) <= car.phi_max_rad + tolerance &&
         std::abs(u.a_mps2) <= car.a_max_mps2 + tolerance &&
         std::abs(u.zeta_radps) <= car.zeta_max_radps + tolerance;
}

double heading_change_to_centre_steering_rad(const State & s, const CarParams & car)
{
  // theta' = v tan(phi) / L with phi(t) = phi0 - sign(phi0) zeta_max t until phi = 0: the
  // integral of tan from 0 to |phi0| is -ln cos |phi0|.
  const double phi = std::min(std::abs(s.phi_rad), car.phi_max_rad);
  const double turn = s.v_mps * -std::log(std::cos(phi)) / (car.wheelbase_m * car.zeta_max_radps);
  return std::copysign(turn, s.phi_rad);
}

}  // namespace coopnav::kinematics
