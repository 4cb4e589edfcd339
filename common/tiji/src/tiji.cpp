#include "coopnav/tiji/tiji.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "coopnav/core/angles.hpp"

namespace coopnav::tiji
{
namespace
{

using Vec5 = Eigen::Matrix<double, 5, 1>;
using Sens = Eigen::Matrix<double, 5, 6>;
using Row6 = Eigen::Matrix<double, 1, 6>;

struct Evaluation
{
  State final_state;
  Sens ds_dp{Sens::Zero()};    // d s_f / d p
  Vec5 ds_dt{Vec5::Zero()};    // d s_f / d t_g = f(s_f, u_bd(t_g))
};

// Column scale of t_g in the pseudo-inverse: < 1 makes a change of t_g dearer than one of p,
// so the minimum-norm step reshapes the controls first and stretches time only when needed.
constexpr double kTimeScale = 0.3;

int step_count(double t_g_s, double dt_s)
{
  return std::max(1, static_cast<int>(std::ceil(t_g_s / dt_s - 1e-9)));
}

Control desired_control(const Coefficients & p, double t)
{
  return Control{p(3) + 2.0 * p(4) * t + 3.0 * p(5) * t * t,
                 p(0) + 2.0 * p(1) * t + 3.0 * p(2) * t * t};
}

Vec5 error_vector(const State & goal, const State & s)
{
  Vec5 e;
  e << goal.x_m - s.x_m, goal.y_m - s.y_m, core::angle_diff(goal.theta_rad, s.theta_rad),
    goal.phi_rad - s.phi_rad, goal.v_mps - s.v_mps;
  return e;
}

// Bounded rollout of eq 5.21-5.27 on a uniform grid, the polynomial evaluated at each step's
// midpoint and held over the step. With `with_sens`, also propagates the sensitivity of the
// state to p by differentiating a midpoint scheme of the same dynamics: a search direction
// only, the line search on the true J keeps every accepted step a descent step.
// kStraightThrough: differentiate as if no bound had clipped the control. Where a bound is
// active the true sensitivity is zero and Gauss-Newton cannot see that pulling the raw profile
// back inside the bounds would help; this direction can (used when the true one fails).
template <bool kWithSens, bool kStraightThrough = false>
Evaluation simulate(const State & start, const Coefficients & p, double t_g_s, double dt_s,
                    const kinematics::CarParams & car, Trajectory * out)
{
  Evaluation ev;
  const int n = step_count(t_g_s, dt_s);
  const double h = t_g_s / n;
  const double inv_l = 1.0 / car.wheelbase_m;
  State s = start;
  Row6 dx = Row6::Zero(), dy = Row6::Zero(), dth = Row6::Zero(), dphi = Row6::Zero(),
       dv = Row6::Zero();
  if (out != nullptr) {
    out->clear();
    out->reserve(static_cast<std::size_t>(n) + 1);
  }
  for (int k = 0; k < n; ++k) {
    const double t_mid = (k + 0.5) * h;
    kinematics::Clip ca = kinematics::Clip::kNone;
    kinematics::Clip cz = kinematics::Clip::kNone;
    const Control u = kinematics::admissible_control(s, desired_control(p, t_mid), h, car, ca, cz);
    if constexpr (kWithSens) {
      Row6 da = Row6::Zero();
      Row6 dz = Row6::Zero();
      if (kStraightThrough || ca == kinematics::Clip::kNone) {
        da << 0.0, 0.0, 0.0, 1.0, 2.0 * t_mid, 3.0 * t_mid * t_mid;
      } else if (ca == kinematics::Clip::kState) {
        da = -dv / h;
      }
      if (kStraightThrough || cz == kinematics::Clip::kNone) {
        dz << 1.0, 2.0 * t_mid, 3.0 * t_mid * t_mid, 0.0, 0.0, 0.0;
      } else if (cz == kinematics::Clip::kState) {
        dz = -dphi / h;
      }
      const double v_m = s.v_mps + 0.5 * h * u.a_mps2;
      const double phi_m = s.phi_rad + 0.5 * h * u.zeta_radps;
      const double tan_m = std::tan(phi_m);
      const double sec2_m = 1.0 + tan_m * tan_m;
      const Row6 dv_m = dv + 0.5 * h * da;
      const Row6 dphi_m = dphi + 0.5 * h * dz;
      const Row6 dth_next = dth + h * inv_l * (dv_m * tan_m + v_m * sec2_m * dphi_m);
      const double th_m = s.theta_rad + 0.5 * h * v_m * tan_m * inv_l;
      const Row6 dth_m = 0.5 * (dth + dth_next);
      const double c = std::cos(th_m);
      const double sn = std::sin(th_m);
      dx += h * (dv_m * c - v_m * sn * dth_m);
      dy += h * (dv_m * sn + v_m * c * dth_m);
      dth = dth_next;
      dv += h * da;
      dphi += h * dz;
    }
    if (out != nullptr) {
      out->push_back({k * h, s, u});
    }
    s = kinematics::step_rk4(s, u, h, car);
  }
  if (out != nullptr) {
    out->push_back({t_g_s, s, Control{}});
  }
  ev.final_state = s;
  if constexpr (kWithSens) {
    ev.ds_dp.row(0) = dx;
    ev.ds_dp.row(1) = dy;
    ev.ds_dp.row(2) = dth;
    ev.ds_dp.row(3) = dphi;
    ev.ds_dp.row(4) = dv;
    const Control u_end = kinematics::admissible_control(s, desired_control(p, t_g_s), h, car);
    const State f = kinematics::derivative(s, u_end, car);
    ev.ds_dt << f.x_m, f.y_m, f.theta_rad, f.phi_rad, f.v_mps;
  }
  return ev;
}

// theta, x, y at arc length S of the curvature polynomial k(s) = k0 + k1 s + k2 s^2 + k3 s^3
// (Simpson's rule), expressed in the start frame.
Eigen::Vector4d spiral_end(double S, const Eigen::Vector4d & k)
{
  auto theta = [&](double s) {
    return s * (k(0) + s * (k(1) / 2.0 + s * (k(2) / 3.0 + s * k(3) / 4.0)));
  };
  constexpr int kN = 16;
  const double h = S / kN;
  double cx = 0.0;
  double cy = 0.0;
  for (int i = 0; i <= kN; ++i) {
    const double w = (i == 0 || i == kN) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    const double th = theta(i * h);
    cx += w * std::cos(th);
    cy += w * std::sin(th);
  }
  Eigen::Vector4d r;
  r << cx * h / 3.0, cy * h / 3.0, theta(S), k(0) + S * (k(1) + S * (k(2) + S * k(3)));
  return r;
}

}  // namespace

Solver::Solver(kinematics::CarParams car, Params params) : car_(car), params_(params) {}

Weights Solver::default_weights() const
{
  Weights w;
  w << params_.lambda_x, params_.lambda_y, params_.lambda_theta, params_.lambda_phi,
    params_.lambda_v;
  return w;
}

double Solver::cost(const State & final_state, const State & goal, const Weights & weights) const
{
  const Vec5 e = error_vector(goal, final_state);
  return std::sqrt((weights.array() * e.array().square()).sum());
}

Trajectory Solver::rollout(const State & start, const Coefficients & p, double t_g_s) const
{
  Trajectory out;
  simulate<false>(start, p, t_g_s, params_.dt_s, car_, &out);
  return out;
}

Coefficients Solver::initial_guess(const Problem & problem) const
{
  const State & s0 = problem.start;
  const State & sg = problem.goal;
  const double T = std::max(problem.t_g_s, 1e-3);
  const double c0 = std::cos(s0.theta_rad);
  const double sn0 = std::sin(s0.theta_rad);
  const double gx = c0 * (sg.x_m - s0.x_m) + sn0 * (sg.y_m - s0.y_m);
  const double gy = -sn0 * (sg.x_m - s0.x_m) + c0 * (sg.y_m - s0.y_m);
  const double dth = core::angle_diff(sg.theta_rad, s0.theta_rad);
  const double chord = std::hypot(gx, gy);
  const double k0 = std::tan(s0.phi_rad) / car_.wheelbase_m;
  const double kg = std::tan(sg.phi_rad) / car_.wheelbase_m;

  // Path: a cubic-curvature spiral from s0 to sg (position, heading and curvature at both
  // ends), solved by a few Newton steps from its small-angle solution.
  double S = chord;
  Eigen::Vector4d k = Eigen::Vector4d::Zero();
  k(0) = k0;
  if (chord > 1e-3) {
    const double half = 0.5 * std::abs(dth);
    S = half > 1e-6 ? chord * half / std::sin(std::min(half, 1.5)) : chord;
    Eigen::Matrix3d A;
    Eigen::Vector3d b;
    A << S * S / 2.0, S * S * S / 3.0, S * S * S * S / 4.0,  //
      S, S * S, S * S * S,                                   //
      S * S * S / 6.0, S * S * S * S / 12.0, S * S * S * S * S / 20.0;
    b << dth - k0 * S, kg - k0, gy - k0 * S * S / 2.0;
    k.tail<3>() = A.partialPivLu().solve(b);
    Eigen::Vector4d target;
    target << gx, gy, dth, kg;
    // Unknowns z = (S, k1, k2, k3); residual scaled so that curvature does not dominate.
    auto residual = [&](double s_len, const Eigen::Vector4d & kk) {
      Eigen::Vector4d r = spiral_end(s_len, kk) - target;
      r(3) *= S;
      return r;
    };
    Eigen::Vector4d r = residual(S, k);
    for (int it = 0; it < 10 && r.norm() > 1e-4 * (1.0 + chord); ++it) {
      Eigen::Matrix4d jac;
      for (int j = 0; j < 4; ++j) {
        double s_len = S;
        Eigen::Vector4d kk = k;
        const double step = j == 0 ? 1e-4 * S : 1e-6 / std::pow(std::max(S, 1.0), j);
        if (j == 0) {
          s_len += step;
        } else {
          kk(j) += step;
        }
        jac.col(j) = (residual(s_len, kk) - r) / step;
      }
      const Eigen::Vector4d dz = jac.partialPivLu().solve(-r);
      if (!dz.allFinite()) {
        break;
      }
      double lambda = 1.0;
      bool improved = false;
      for (int b2 = 0; b2 < 6; ++b2, lambda *= 0.5) {
        const double s_try = S + lambda * dz(0);
        if (s_try <= 0.1 * chord) {
          continue;
        }
        Eigen::Vector4d k_try = k;
        k_try.tail<3>() += lambda * dz.tail<3>();
        const Eigen::Vector4d r_try = residual(s_try, k_try);
        if (r_try.norm() < r.norm()) {
          S = s_try;
          k = k_try;
          r = r_try;
          improved = true;
          break;
        }
      }
      if (!improved) {
        break;
      }
    }
  }

  Coefficients p = Coefficients::Zero();
  // Speed: v(t) - v0 = alpha2 t + beta2 t^2 reaching v_g at T after travelling S.
  const double dv = problem.goal.v_mps - s0.v_mps;
  const double e = S - s0.v_mps * T;
  const double beta2 = 6.0 * (dv * T / 2.0 - e) / (T * T * T);
  const double alpha2 = (dv - beta2 * T * T) / T;
  p(3) = alpha2;
  p(4) = beta2;

  // Steering: phi(t) - phi0 = alpha1 t + beta1 t^2 + gamma1 t^3 fitted by least squares to
  // atan(L k(s(t))) along the speed profile.
  constexpr int kM = 10;
  Eigen::Matrix<double, kM, 3> A;
  Eigen::Matrix<double, kM, 1> b;
  double s_prev = 0.0;
  for (int i = 0; i < kM; ++i) {
    const double t = T * (i + 1) / kM;
    double s = s0.v_mps * t + alpha2 * t * t / 2.0 + beta2 * t * t * t / 3.0;
    s = std::clamp(std::max(s, s_prev), 0.0, S);
    s_prev = s;
    const double kappa = k(0) + s * (k(1) + s * (k(2) + s * k(3)));
    const double phi =
      std::clamp(std::atan(car_.wheelbase_m * kappa), -car_.phi_max_rad, car_.phi_max_rad);
    const double w = i == kM - 1 ? 3.0 : 1.0;
    A.row(i) << w * t, w * t * t, w * t * t * t;
    b(i) = w * (phi - s0.phi_rad);
  }
  const Eigen::Vector3d c = (A.transpose() * A).ldlt().solve(A.transpose() * b);
  if (c.allFinite()) {
    p.head<3>() = c;
  }
  return p;
}

Result Solver::solve(const Problem & problem) const { return solve(problem, default_weights()); }

Result Solver::solve(const Problem & problem, const Weights & weights) const
{
  Result best = solve_from(problem, initial_guess(problem), weights);
  if (best.success || problem.mode != TimeMode::kFree) {
    return best;
  }
  // A poor t_g estimate can lead the free-time descent into a local minimum that shortens
  // t_g: restart from longer and shorter estimates (only paid when the first run fails).
  for (const double factor : {1.3, 0.8, 1.7}) {
    Problem restart = problem;
    restart.t_g_s = problem.t_g_s * factor;
    Result r = solve_from(restart, initial_guess(restart), weights);
    r.iterations += best.iterations;
    if (r.cost < best.cost) {
      best = r;
    } else {
      best.iterations = r.iterations;
    }
    if (best.success) {
      break;
    }
  }
  return best;
}

Result Solver::solve_from(const Problem & problem, const Coefficients & p0,
                          const Weights & weights) const
{
  const bool free_time = problem.mode == TimeMode::kFree;
  const Vec5 sqrt_w = weights.array().sqrt();
  Coefficients p = p0;
  double T = problem.t_g_s;
  if (free_time) {
    T = std::clamp(T, params_.t_g_min_s, params_.t_g_max_s);
  }
  T = std::max(T, 1e-3);

  Evaluation ev = simulate<true>(problem.start, p, T, params_.dt_s, car_, nullptr);
  double J = cost(ev.final_state, problem.goal, weights);
  double mu = params_.damping;
  int iterations = 0;
  int stalled = 0;
  while (J > params_.epsilon && iterations < params_.i_max) {
    ++iterations;
    const int m = free_time ? 7 : 6;
    // Columns in normalised time (beta T, gamma T^2) so the pseudo-inverse weighs the three
    // polynomial terms alike whatever t_g is.
    Eigen::Matrix<double, 7, 1> scale;
    scale << 1.0, 1.0 / T, 1.0 / (T * T), 1.0, 1.0 / T, 1.0 / (T * T), kTimeScale;
    const Vec5 r = sqrt_w.cwiseProduct(error_vector(problem.goal, ev.final_state));

    // Tries one correction direction with backtracking on tau; true if J decreased.
    auto try_direction = [&](const Evaluation & sens, double mu_rel) {
      Eigen::Matrix<double, 5, 7> jac = Eigen::Matrix<double, 5, 7>::Zero();
      for (int j = 0; j < 6; ++j) {
        jac.col(j) = sqrt_w.cwiseProduct(sens.ds_dp.col(j)) * scale(j);
      }
      if (free_time) {
        jac.col(6) = sqrt_w.cwiseProduct(sens.ds_dt) * scale(6);
      }
      const auto Jm = jac.leftCols(m);
      const Eigen::Matrix<double, 5, 5> jjt = Jm * Jm.transpose();
      // Damped pseudo-inverse: dq = J^T (J J^T + mu I)^-1 r, the minimum-norm Gauss-Newton
      // step when mu -> 0 (the system is under-determined: 6 or 7 unknowns, 5 equations).
      const double mu_abs = mu_rel * std::max(1.0, jjt.trace() / 5.0);
      const Eigen::Matrix<double, 5, 5> reg =
        jjt + mu_abs * Eigen::Matrix<double, 5, 5>::Identity();
      Eigen::Matrix<double, 7, 1> dq = Eigen::Matrix<double, 7, 1>::Zero();
      dq.head(m) = Jm.transpose() * reg.ldlt().solve(r);
      if (!dq.allFinite()) {
        return false;
      }
      double tau = params_.tau;
      for (int b = 0; b <= params_.backtracking_max; ++b, tau *= 0.5) {
        Coefficients p_try = p;
        for (int j = 0; j < 6; ++j) {
          p_try(j) += tau * scale(j) * dq(j);
        }
        double T_try = T;
        if (free_time) {
          T_try = std::clamp(T + tau * scale(6) * dq(6), params_.t_g_min_s, params_.t_g_max_s);
        }
        Evaluation ev_try = simulate<true>(problem.start, p_try, T_try, params_.dt_s, car_, nullptr);
        const double J_try = cost(ev_try.final_state, problem.goal, weights);
        if (J_try < J) {
          stalled = J_try > J * (1.0 - 1e-2) ? stalled + 1 : 0;
          p = p_try;
          T = T_try;
          ev = ev_try;
          J = J_try;
          mu = b == 0 ? std::max(params_.damping, mu * 0.1) : std::min(mu * 10.0, 1.0);
          return true;
        }
      }
      return false;
    };

    // Order of directions: the true sensitivity (Gauss-Newton), then the straight-through
    // one when bounds flatten the true one (or progress has stalled), then a heavily damped
    // (gradient-like) step.
    bool accepted = false;
    if (stalled < 2) {
      accepted = try_direction(ev, mu);
    }
    if (!accepted) {
      const Evaluation st =
        simulate<true, true>(problem.start, p, T, params_.dt_s, car_, nullptr);
      accepted = try_direction(st, mu);
      if (accepted) {
        stalled = 0;
      }
    }
    if (!accepted) {
      accepted = try_direction(ev, std::max(mu * 1e3, 1e-2));
    }
    if (!accepted || stalled >= 60) {
      break;
    }
  }

  Result res;
  res.p = p;
  res.t_g_s = T;
  res.iterations = iterations;
  res.cost = J;
  res.success = J <= params_.epsilon;
  simulate<false>(problem.start, p, T, params_.dt_s, car_, &res.trajectory);
  res.final_state = res.trajectory.back().state;
  return res;
}

}  // namespace coopnav::tiji
