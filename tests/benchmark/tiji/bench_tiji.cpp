// Benchmark of the MDL / CDL local planners (issue W3). Prints Markdown tables.
//
// Problems: a fixed, seeded set on hand-built corridors (lane 3.5 m):
//   straight    200 m straight, MDL free problem (goal horizon_m ahead, v_g = v_max capped)
//   curve       gentle bends, radius 25-80 m, 30-90 degrees, MDL free
//   turn        crossroad-like 90-degree turns, radius 8-15 m, left and right, MDL free
//   stop-and-go MDL free near the end of an itinerary (v_g = 0), or from standstill
//   slot        CDL fixed t_g: reach s0 + d at t_g with a slot speed, on any of the corridors
// Every start is perturbed off the centreline (lateral +-0.3 m, heading +-0.05 rad), with phi
// near the lane curvature and a speed not above the lane's lateral-acceleration limit.
//
// Planners: Tiji alone (no road check), DL-Tiji (road check + splitting), and OMPL's
// ompl::control::RRT on the same model and bounds with the footprint-in-lane validity check,
// given a wall-clock budget per problem and a goal region of 0.5 m / 0.1 rad / 1 m/s (looser than
// Tiji's 0.1 m / 0.02 rad / 0.1 m/s). OMPL has no time in its state: it cannot honour a fixed t_g.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "coopnav/core/angles.hpp"
#include "coopnav/escape/kinodynamic_planner.hpp"
#include "coopnav/tiji/corridor_builder.hpp"
#include "coopnav/tiji/dl_tiji.hpp"
#include "coopnav/tiji/local_planner.hpp"
#include "coopnav/tiji/setup.hpp"

namespace tiji = coopnav::tiji;
namespace kin = coopnav::kinematics;
namespace esc = coopnav::escape;
using coopnav::core::kPi;

namespace
{

struct Case
{
  std::string category;
  const tiji::Corridor * corridor{nullptr};
  tiji::LocalProblem local;
};

struct Outcome
{
  bool success{false};
  bool solved{true};     // a trajectory was returned at all
  double pos_err_m{0.0};
  double heading_err_rad{0.0};
  double speed_err_mps{0.0};
  double time_err_s{0.0};
  int iterations{0};
  double time_ms{0.0};
  bool split{false};
};

double percentile(std::vector<double> v, double q)
{
  if (v.empty()) {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * v.size())));
  return v[i];
}

void errors(Outcome & o, const kin::State & f, const kin::State & g, double t_end, const tiji::Problem & pb)
{
  o.pos_err_m = std::hypot(f.x_m - g.x_m, f.y_m - g.y_m);
  o.heading_err_rad = std::abs(coopnav::core::angle_diff(f.theta_rad, g.theta_rad));
  o.speed_err_mps = std::abs(f.v_mps - g.v_mps);
  o.time_err_s = pb.mode == tiji::TimeMode::kFixed ? std::abs(t_end - pb.t_g_s) : 0.0;
}

std::vector<Case> make_cases(std::vector<tiji::Corridor> & store, const kin::CarParams & car,
                             const tiji::Params & prm, int per_category)
{
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  store.clear();
  store.reserve(64);
  std::vector<std::size_t> straight, curve, turn, stop;
  store.push_back(tiji::build_corridor({}, {{200, 0}}, 3.5));
  straight.push_back(0);
  for (double r : {25.0, 40.0, 60.0, 80.0}) {
    for (double deg : {30.0, 60.0, 90.0}) {
      for (double sign : {1.0, -1.0}) {
        store.push_back(tiji::build_corridor(
          {}, {{30, 0}, {deg * kPi / 180 * r, sign / r}, {40, 0}}, 3.5));
        curve.push_back(store.size() - 1);
      }
    }
  }
  for (double r : {8.0, 10.0, 12.0, 15.0}) {
    for (double sign : {1.0, -1.0}) {
      store.push_back(tiji::build_corridor({}, {{30, 0}, {kPi / 2 * r, sign / r}, {40, 0}}, 3.5));
      turn.push_back(store.size() - 1);
    }
  }
  store.push_back(tiji::build_corridor({}, {{60, 0}}, 3.5));
  stop.push_back(store.size() - 1);
  store.push_back(tiji::build_corridor({}, {{20, 0}, {kPi / 4 * 30, 1.0 / 30}, {20, 0}}, 3.5));
  stop.push_back(store.size() - 1);

  auto start_on = [&](const tiji::Corridor & c, double s0, double v_hi) {
    const double kappa = c.max_abs_curvature_1pm(s0 - 5.0, s0 + 8.0);
    double v_cap = car.v_max_mps;
    if (kappa > 1e-6) {
      v_cap = std::min(v_cap, std::sqrt(prm.a_lat_max_mps2 / kappa));
    }
    const double h = c.heading_rad(s0) + 0.1 * (u(rng) - 0.5);
    const double lat = 0.6 * (u(rng) - 0.5);
    const auto p = c.position(s0);
    const double phi = std::atan(car.wheelbase_m * c.curvature_1pm(s0)) + 0.04 * (u(rng) - 0.5);
    return kin::State{p.x() - lat * std::sin(c.heading_rad(s0)),
                      p.y() + lat * std::cos(c.heading_rad(s0)), h, phi,
                      std::min(v_hi, v_cap) * u(rng)};
  };

  std::vector<Case> cases;
  auto pick = [&](const std::vector<std::size_t> & ids) {
    return &store[ids[static_cast<std::size_t>(u(rng) * ids.size()) % ids.size()]];
  };
  for (int i = 0; i < per_category; ++i) {
    const tiji::Corridor * c = pick(straight);
    const kin::State s = start_on(*c, 5.0 + 150.0 * u(rng), car.v_max_mps);
    cases.push_back({"straight", c, tiji::make_free_problem(*c, s, car, prm)});
  }
  for (int i = 0; i < per_category; ++i) {
    const tiji::Corridor * c = pick(curve);
    const kin::State s = start_on(*c, 10.0 + (c->length_m() - 45.0) * u(rng), car.v_max_mps);
    cases.push_back({"curve", c, tiji::make_free_problem(*c, s, car, prm)});
  }
  for (int i = 0; i < per_category; ++i) {
    const tiji::Corridor * c = pick(turn);
    const kin::State s = start_on(*c, 10.0 + (c->length_m() - 45.0) * u(rng), car.v_max_mps);
    cases.push_back({"turn", c, tiji::make_free_problem(*c, s, car, prm)});
  }
  for (int i = 0; i < per_category; ++i) {
    const tiji::Corridor * c = pick(stop);
    kin::State s;
    if (i % 2 == 0) {  // stop at the end of the itinerary, from speed
      s = start_on(*c, c->length_m() - prm.horizon_m * (0.6 + 0.4 * u(rng)), 10.0);
    } else {  // go: from standstill
      s = start_on(*c, 2.0 + 20.0 * u(rng), 0.0);
      s.v_mps = 0.0;
    }
    cases.push_back({"stop-and-go", c, tiji::make_free_problem(*c, s, car, prm)});
  }
  std::vector<std::size_t> all_ids;
  for (auto * ids : {&straight, &curve, &turn}) {
    all_ids.insert(all_ids.end(), ids->begin(), ids->end());
  }
  for (int i = 0; i < per_category; ++i) {
    const tiji::Corridor * c = pick(all_ids);
    const kin::State s = start_on(*c, 10.0 + (c->length_m() - 55.0) * u(rng), 10.0);
    const double d = 15.0 + 25.0 * u(rng);
    const double s_target = c->project(s.position()).s_m + d;
    double v_slot = 2.0 + 8.0 * u(rng);
    const double kappa = c->max_abs_curvature_1pm(s_target - 5.0, s_target + 5.0);
    if (kappa > 1e-6) {
      v_slot = std::min(v_slot, std::sqrt(prm.a_lat_max_mps2 / kappa));
    }
    // Slot time: the constant-acceleration time, stretched by up to 30 % (slowed by priority).
    const double t_g = 2.0 * d / std::max(s.v_mps + v_slot, 0.5) * (1.0 + 0.3 * u(rng));
    cases.push_back({"slot (fixed t_g)", c, tiji::make_fixed_problem(*c, s, s_target, t_g, v_slot, car)});
  }
  return cases;
}

struct Row
{
  std::string planner;
  std::string category;
  std::vector<Outcome> out;
};

void print_table(const std::vector<Row> & rows)
{
  std::printf(
    "| planner | problems | N | success | pos err m (med / p99) | heading err rad (med / p99) | "
    "speed err m/s (med / p99) | t_g err s (p99) | iterations (med / p99) | time ms (med / p99) | "
    "split |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row & r : rows) {
    std::vector<double> pe, he, se, te, it, tm;
    int ok = 0;
    int split = 0;
    for (const Outcome & o : r.out) {
      ok += o.success ? 1 : 0;
      split += o.split ? 1 : 0;
      pe.push_back(o.pos_err_m);
      he.push_back(o.heading_err_rad);
      se.push_back(o.speed_err_mps);
      te.push_back(o.time_err_s);
      it.push_back(o.iterations);
      tm.push_back(o.time_ms);
    }
    const double n = static_cast<double>(r.out.size());
    std::printf(
      "| %s | %s | %zu | %.1f %% | %.3f / %.2f | %.4f / %.3f | %.3f / %.2f | %.2f | %.0f / %.0f | "
      "%.3f / %.3f | %s |\n",
      r.planner.c_str(), r.category.c_str(), r.out.size(), 100.0 * ok / n, percentile(pe, 0.5),
      percentile(pe, 0.99), percentile(he, 0.5), percentile(he, 0.99), percentile(se, 0.5),
      percentile(se, 0.99), percentile(te, 0.99), percentile(it, 0.5), percentile(it, 0.99),
      percentile(tm, 0.5), percentile(tm, 0.99),
      r.planner == "DL-Tiji" ? (std::to_string(split) + " n>1").c_str() : "-");
  }
}

}  // namespace

int main(int argc, char ** argv)
{
  double ompl_budget_ms = 5.0;
  int per_category = 220;
  bool run_ompl = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--ompl-budget-ms") && i + 1 < argc) {
      ompl_budget_ms = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--quick")) {
      per_category = 40;
    } else if (!std::strcmp(argv[i], "--no-ompl")) {
      run_ompl = false;
    }
  }
  const kin::CarParams car;
  const tiji::Params prm;
  std::vector<tiji::Corridor> corridors;
  const std::vector<Case> cases = make_cases(corridors, car, prm, per_category);
  const tiji::Solver solver(car, prm);
  const tiji::DlSolver dl(solver);
  esc::KinodynamicPlanner::set_seed(7);
  esc::EscapeParams ep;
  ep.solve_time_s = ompl_budget_ms * 1e-3;
  const esc::KinodynamicPlanner ompl_planner(car, ep);
  const kin::Footprint footprint = kin::Footprint::from(car);

  std::vector<std::string> categories;
  for (const Case & c : cases) {
    if (std::find(categories.begin(), categories.end(), c.category) == categories.end()) {
      categories.push_back(c.category);
    }
  }
  std::vector<Row> rows;
  auto row_for = [&](const std::string & planner, const std::string & cat) -> Row & {
    for (Row & r : rows) {
      if (r.planner == planner && r.category == cat) {
        return r;
      }
    }
    rows.push_back({planner, cat, {}});
    return rows.back();
  };
  using clock = std::chrono::steady_clock;
  for (const Case & c : cases) {
    const tiji::Problem & pb = c.local.problem;
    {
      const auto t0 = clock::now();
      const tiji::Result r = solver.solve(pb);
      const auto t1 = clock::now();
      Outcome o;
      o.success = r.success;
      o.iterations = r.iterations;
      o.time_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      errors(o, r.final_state, pb.goal, r.trajectory.back().t_s, pb);
      row_for("Tiji", c.category).out.push_back(o);
      row_for("Tiji", "all").out.push_back(o);
    }
    {
      const auto t0 = clock::now();
      const tiji::DlResult r = dl.solve(pb, *c.corridor, c.local.s_start_m, c.local.s_goal_m);
      const auto t1 = clock::now();
      Outcome o;
      o.success = r.success;
      o.iterations = r.iterations;
      o.split = r.success && r.n_used > 1;
      o.time_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      errors(o, r.final_state, pb.goal, r.trajectory.back().t_s, pb);
      row_for("DL-Tiji", c.category).out.push_back(o);
      row_for("DL-Tiji", "all").out.push_back(o);
    }
  }
  if (run_ompl) {
    for (const Case & c : cases) {
      const tiji::Problem & pb = c.local.problem;
      const tiji::Corridor & cor = *c.corridor;
      esc::EscapeProblem ep_pb;
      ep_pb.start = pb.start;
      ep_pb.goal = pb.goal;
      const double lo = c.local.s_start_m - 10.0;
      const double hi = c.local.s_goal_m + 10.0;
      double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
      for (double s = lo; s <= hi; s += 1.0) {
        const auto p = cor.position(s);
        x0 = std::min(x0, p.x());
        x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y());
        y1 = std::max(y1, p.y());
      }
      ep_pb.x_min_m = x0 - 5.0;
      ep_pb.x_max_m = x1 + 5.0;
      ep_pb.y_min_m = y0 - 5.0;
      ep_pb.y_max_m = y1 + 5.0;
      ep_pb.is_valid = [&cor, &footprint, lo, hi](double x, double y, double th) {
        const double s = cor.project({x, y}, lo, hi).s_m;
        return cor.contains_footprint(footprint, x, y, th, s, 0.0);
      };
      const auto t0 = clock::now();
      const esc::EscapeResult r = ompl_planner.solve(ep_pb);
      const auto t1 = clock::now();
      Outcome o;
      o.success = r.success;
      o.time_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      if (!r.trajectory.empty()) {
        errors(o, r.trajectory.back().state, pb.goal, r.trajectory.back().t_s, pb);
      } else {
        errors(o, pb.start, pb.goal, 0.0, pb);
      }
      const std::string name = "OMPL RRT " + std::to_string(static_cast<int>(ompl_budget_ms)) + " ms";
      row_for(name, c.category).out.push_back(o);
      row_for(name, "all").out.push_back(o);
    }
  }
  // Group rows by category for side-by-side reading.
  std::vector<Row> ordered;
  categories.push_back("all");
  for (const std::string & cat : categories) {
    for (const Row & r : rows) {
      if (r.category == cat) {
        ordered.push_back(r);
      }
    }
  }
  std::printf("%zu problems (seed 20261213), car: L=%.2f m v_max=%.1f m/s a_max=%.1f m/s^2 "
              "phi_max=%.2f rad zeta_max=%.2f rad/s, Tiji dt=%.2f s eps=%.1f i_max=%d\n\n",
              cases.size(), car.wheelbase_m, car.v_max_mps, car.a_max_mps2, car.phi_max_rad,
              car.zeta_max_radps, prm.dt_s, prm.epsilon, prm.i_max);
  print_table(ordered);
  return 0;
}
