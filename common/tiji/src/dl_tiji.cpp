#include "coopnav/tiji/dl_tiji.hpp"

#include <algorithm>
#include <cmath>

namespace coopnav::tiji
{
namespace
{

// Arc length reached by the rear axle at each sample (monotone, searched near the previous).
std::vector<double> progress(const Trajectory & trajectory, const Corridor & corridor,
                             double s_start_m)
{
  std::vector<double> s(trajectory.size(), s_start_m);
  double prev = s_start_m;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const auto & st = trajectory[i].state;
    const double si = corridor.project(st.position(), prev - 2.0, prev + 5.0).s_m;
    prev = std::max(prev, si);
    s[i] = prev;
  }
  return s;
}

void append(Trajectory & whole, const Trajectory & part, double t_offset_s)
{
  if (!whole.empty()) {
    whole.pop_back();  // the previous piece's end is this piece's first sample
  }
  for (const auto & sample : part) {
    whole.push_back({sample.t_s + t_offset_s, sample.state, sample.control});
  }
}

}  // namespace

bool inside_corridor(const Trajectory & trajectory, const Corridor & corridor,
                     const kinematics::Footprint & footprint, double s_start_m, double margin_m)
{
  double prev = s_start_m;
  for (const auto & sample : trajectory) {
    const auto & st = sample.state;
    prev = std::max(prev, corridor.project(st.position(), prev - 2.0, prev + 5.0).s_m);
    if (!corridor.contains_footprint(footprint, st.x_m, st.y_m, st.theta_rad, prev, margin_m)) {
      return false;
    }
  }
  return true;
}

DlSolver::DlSolver(Solver solver)
: solver_(std::move(solver)), footprint_(kinematics::Footprint::from(solver_.car()))
{
}

DlResult DlSolver::solve(const Problem & problem, const Corridor & corridor) const
{
  const double s0 = corridor.project(problem.start.position()).s_m;
  const double sg = corridor.project(problem.goal.position()).s_m;
  return solve(problem, corridor, s0, sg);
}

DlResult DlSolver::solve(const Problem & problem, const Corridor & corridor, double s_start_m,
                         double s_goal_m) const
{
  const Params & prm = solver_.params();
  const Weights w = solver_.default_weights();
  const Result unsplit = solver_.solve(problem);
  DlResult best = split_solve(problem, corridor, s_start_m, s_goal_m, 1, 0, w, &unsplit);
  int iterations = unsplit.iterations;
  best.iterations = iterations;
  if (best.success) {
    return best;
  }
  // Alg. 4: n = 2, 3, ... until success or the bound.
  for (int n = 2; n <= prm.split_max; ++n) {
    DlResult r = split_solve(problem, corridor, s_start_m, s_goal_m, n, 0, w, &unsplit);
    iterations += r.iterations;
    const bool better =
      r.complete && (r.success || (r.inside_corridor && !best.inside_corridor) ||
                     (r.inside_corridor == best.inside_corridor && r.cost < best.cost));
    if (better) {
      best = std::move(r);
    }
    if (best.success) {
      break;
    }
  }
  best.iterations = iterations;
  return best;
}

DlResult DlSolver::split_solve(const Problem & problem, const Corridor & corridor,
                               double s_start_m, double s_goal_m, int n, int depth,
                               const Weights & goal_weights, const Result * unsplit) const
{
  const Params & prm = solver_.params();
  const kinematics::CarParams & car = solver_.car();
  DlResult out;
  Result whole = unsplit != nullptr
                   ? *unsplit
                   : solver_.solve(problem, goal_weights);
  out.iterations = unsplit != nullptr ? 0 : whole.iterations;
  const bool whole_inside =
    inside_corridor(whole.trajectory, corridor, footprint_, s_start_m, prm.lane_margin_m);
  const bool whole_ok = whole.success && whole_inside;
  // Alg. 3 line 3: split only when the single piece fails; n == 1 is plain Tiji (Alg. 1).
  if (whole_ok || n <= 1 || depth > prm.split_depth_max || s_goal_m - s_start_m < 1.0) {
    out.success = whole_ok;
    out.inside_corridor = whole_inside;
    out.n_used = 1;
    out.cost = solver_.cost(whole.final_state, problem.goal, goal_weights);
    out.final_state = whole.final_state;
    out.trajectory = whole.trajectory;
    out.pieces.push_back({problem.start, problem.goal, 0.0, std::move(whole)});
    return out;
  }

  // Split states on the centreline; timing and speed from the unsplit attempt.
  const std::vector<double> s_of_t = progress(whole.trajectory, corridor, s_start_m);
  const double T = problem.t_g_s;
  std::vector<double> t_k(n + 1, 0.0);
  std::vector<State> g_k(n + 1);
  std::vector<double> s_k(n + 1, s_start_m);
  t_k[n] = T;
  g_k[n] = problem.goal;
  s_k[n] = s_goal_m;
  for (int k = 1; k < n; ++k) {
    const double s = s_start_m + (s_goal_m - s_start_m) * k / n;
    s_k[k] = s;
    double t = T * k / n;
    double v = problem.start.v_mps + (problem.goal.v_mps - problem.start.v_mps) * k / n;
    const auto it = std::lower_bound(s_of_t.begin(), s_of_t.end(), s);
    if (it != s_of_t.end()) {
      const auto i = static_cast<std::size_t>(it - s_of_t.begin());
      const double t_end = whole.trajectory.back().t_s;
      // Scaled to the requested t_g (the unsplit attempt may have optimised its own).
      t = whole.trajectory[i].t_s * (t_end > 0.0 ? T / t_end : 1.0);
      v = whole.trajectory[i].state.v_mps;
    }
    const double kappa = corridor.curvature_1pm(s);
    if (std::abs(kappa) > 1e-6) {
      v = std::min(v, std::sqrt(prm.a_lat_max_mps2 / std::abs(kappa)));
    }
    t_k[k] = std::clamp(t, t_k[k - 1] + 0.05 * T / n, T - 0.05 * T * (n - k) / n);
    const core::Vec2 pos = corridor.position(s);
    g_k[k] = State{pos.x(), pos.y(), corridor.heading_rad(s),
                   std::clamp(std::atan(car.wheelbase_m * kappa), -0.9 * car.phi_max_rad,
                              0.9 * car.phi_max_rad),
                   std::clamp(v, 0.0, car.v_max_mps)};
  }

  Weights relaxed = goal_weights;
  relaxed(3) = 1.0 / (prm.intermediate_phi_tolerance_rad * prm.intermediate_phi_tolerance_rad);
  relaxed(4) = 1.0 / (prm.intermediate_speed_tolerance_mps * prm.intermediate_speed_tolerance_mps);

  out.success = true;
  out.n_used = n;
  State start = problem.start;
  double t_offset = 0.0;
  for (int k = 1; k <= n; ++k) {
    Problem sub{start, g_k[k], t_k[k] - t_k[k - 1], problem.mode};
    if (problem.mode == TimeMode::kFixed && k == n) {
      sub.t_g_s = std::max(T - t_offset, 1e-2);  // the slot's end time is binding
    }
    const Weights & wk = k == n ? goal_weights : relaxed;
    DlResult piece = split_solve(sub, corridor, s_k[k - 1], s_k[k], n, depth + 1, wk, nullptr);
    out.iterations += piece.iterations;
    out.success = out.success && piece.success;
    if (!piece.success) {
      // The whole attempt fails anyway: stop here (Alg. 3 would solve the remaining pieces).
      out.complete = false;
    }
    for (auto & pc : piece.pieces) {
      pc.t_offset_s += t_offset;
      out.pieces.push_back(std::move(pc));
    }
    append(out.trajectory, piece.trajectory, t_offset);
    t_offset = out.trajectory.back().t_s;
    start = piece.final_state;
    if (!out.complete) {
      break;
    }
  }
  out.final_state = start;
  out.inside_corridor =
    inside_corridor(out.trajectory, corridor, footprint_, s_start_m, prm.lane_margin_m);
  out.cost = solver_.cost(out.final_state, problem.goal, goal_weights);
  out.success = out.success && out.inside_corridor && out.cost <= prm.epsilon;
  return out;
}

}  // namespace coopnav::tiji
