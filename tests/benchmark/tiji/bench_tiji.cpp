// Benchmark of the MDL / CDL local planners (issue W3). Prints Markdown tables.
//
// Problems: a fixed, seeded set sampled along roads. With the shared maps (CI, or --map FILE)
// the roads are the itineraries the fleet drives on Krems (real OSM; scenario of 60 vehicles,
// corridors by corridor_from_itinerary, trips with a U-turn left out); without them, hand-built
// corridors (straights, bends of radius 25-80 m, 90-degree turns of radius 8-15 m; lane 3.5 m),
// and the table says so. Categories, by what lies within the MDL horizon ahead of the start:
//   straight    no crossroad, |curvature| < 0.01 1/m: MDL free problem (goal horizon_m ahead)
//   curve       no crossroad, a bend of radius <= 100 m, MDL free
//   turn        a crossroad turn of more than 30 degrees (hand-built: the 90-degree arc), MDL free
//   stop-and-go MDL free near the end of the itinerary (v_g = 0), or from standstill
//   slot        CDL fixed t_g: reach s0 + d (d in 15-40 m) at t_g with a slot speed in 2-10 m/s,
//               t_g drawn between the shortest feasible time and 1.6 times it, where "feasible"
//               is the 1-D speed profile with 0.8 a_max and the lateral-acceleration cap, so no
//               problem is unreachable by construction
// Every start is off the centreline by what Tiji's own tolerance leaves (lateral +-0.15 m,
// heading +-0.03 rad), with phi near the lane curvature and a speed below the lateral limit.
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
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "coopnav/core/angles.hpp"
#include "coopnav/escape/kinodynamic_planner.hpp"
#include "coopnav/config/config.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/runtime/planning_params.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/tiji/corridor_builder.hpp"
#include "coopnav/tiji/dl_tiji.hpp"
#include "coopnav/tiji/itinerary_corridor.hpp"
#include "coopnav/tiji/local_planner.hpp"
#include "coopnav/tiji/setup.hpp"

namespace tiji = coopnav::tiji;
namespace kin = coopnav::kinematics;
namespace esc = coopnav::escape;
namespace map = coopnav::map;
using coopnav::core::kPi;

namespace
{

/// A corridor and where its crossroad turns are (corridor arc lengths).
struct Road
{
  tiji::Corridor corridor;
  struct Turn
  {
    double entry_s_m, exit_s_m, angle_rad;
  };
  std::vector<Turn> turns;
};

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

std::vector<Road> krems_roads(const std::string & path, const kin::CarParams & car, int & left_out)
{
  const map::CityMap city = map::load_city(path);
  coopnav::scenario::ScenarioParams sp;
  sp.vehicles = 60;
  sp.dynamic_ratio = 0.0;
  sp.max_route_m = 1000.0;
  std::vector<Road> roads;
  left_out = 0;
  for (const auto & trip : coopnav::scenario::make_trips(city, sp)) {
    const map::Itinerary it(city, trip.route);
    Road road{tiji::corridor_from_itinerary(it), {}};
    // Tighter than the smallest turning circle (U-turns at dead ends or as a last resort at a
    // crossroad): a three-point turn, not a local-planning problem.
    if (road.corridor.max_abs_curvature_1pm(0.0, road.corridor.length_m()) >
        std::tan(car.phi_max_rad) / car.wheelbase_m) {
      ++left_out;
      continue;
    }
    for (const auto & pass : it.crossroads()) {
      const double angle = coopnav::core::angle_diff(it.heading_rad(pass.exit_s_m + 0.1),
                                                     it.heading_rad(pass.entry_s_m - 0.1));
      road.turns.push_back({road.corridor.project(it.position(pass.entry_s_m)).s_m,
                            road.corridor.project(it.position(pass.exit_s_m)).s_m, angle});
    }
    roads.push_back(std::move(road));
  }
  return roads;
}

std::vector<Road> hand_built_roads()
{
  std::vector<Road> roads;
  roads.push_back({tiji::build_corridor({}, {{200, 0}}, 3.5), {}});
  for (double r : {25.0, 40.0, 60.0, 80.0}) {
    for (double deg : {30.0, 60.0, 90.0}) {
      for (double sign : {1.0, -1.0}) {
        roads.push_back(
          {tiji::build_corridor({}, {{30, 0}, {deg * kPi / 180 * r, sign / r}, {40, 0}}, 3.5), {}});
      }
    }
  }
  for (double r : {8.0, 10.0, 12.0, 15.0}) {
    for (double sign : {1.0, -1.0}) {
      roads.push_back({tiji::build_corridor({}, {{30, 0}, {kPi / 2 * r, sign / r}, {40, 0}}, 3.5),
                       {{30.0, 30.0 + kPi / 2 * r, sign * kPi / 2}}});
    }
  }
  return roads;
}

// 1-D feasibility of a slot: covering d in exactly T from v0 to v1 with |a| <= a and
// v in [0, v_cap]. The longest distance accelerates first (cruising at v_cap if reached), the
// shortest brakes first (waiting at standstill if T allows).
bool slot_feasible(double d, double T, double v0, double v1, double a, double v_cap)
{
  if (T * a < std::abs(v1 - v0)) {
    return false;
  }
  double v_hi = 0.5 * (v0 + v1 + a * T);
  double d_max = 0.0;
  if (v_hi <= v_cap) {
    d_max = (2.0 * v_hi * v_hi - v0 * v0 - v1 * v1) / (2.0 * a);
  } else {
    const double t_ramps = (2.0 * v_cap - v0 - v1) / a;
    d_max = (2.0 * v_cap * v_cap - v0 * v0 - v1 * v1) / (2.0 * a) + v_cap * (T - t_ramps);
  }
  const double v_lo = 0.5 * (v0 + v1 - a * T);
  const double d_min = v_lo >= 0.0 ? (v0 * v0 + v1 * v1 - 2.0 * v_lo * v_lo) / (2.0 * a)
                                   : (v0 * v0 + v1 * v1) / (2.0 * a);
  return d >= d_min && d <= d_max;
}

std::vector<Case> make_cases(const std::vector<Road> & roads, const kin::CarParams & car,
                             const tiji::Params & prm, int per_category)
{
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto v_limit = [&](const tiji::Corridor & c, double s_lo, double s_hi) {
    const double kappa = c.max_abs_curvature_1pm(s_lo, s_hi);
    return kappa > 1e-6 ? std::min(car.v_max_mps, std::sqrt(prm.a_lat_max_mps2 / kappa)) : car.v_max_mps;
  };
  // Fastest a car that keeps the lateral limit can be at s0: it must still be able to brake
  // (with a_plan) to every curve's limit within the next 60 m.
  auto v_allowed = [&](const tiji::Corridor & c, double s0) {
    const double a_b = prm.a_plan_fraction * car.a_max_mps2;
    double v = v_limit(c, s0 - 5.0, s0 + 5.0);
    for (double ds = 5.0; ds <= 60.0; ds += 1.0) {
      const double vk = v_limit(c, s0 + ds - 1.0, s0 + ds + 1.0);
      v = std::min(v, std::sqrt(vk * vk + 2.0 * a_b * ds));
    }
    return v;
  };
  auto start_on = [&](const tiji::Corridor & c, double s0, double v_hi) {
    const double v_cap = v_allowed(c, s0);
    const double h = c.heading_rad(s0) + 0.06 * (u(rng) - 0.5);
    const double lat = 0.3 * (u(rng) - 0.5);
    const auto p = c.position(s0);
    const double phi = std::clamp(std::atan(car.wheelbase_m * c.curvature_1pm(s0)) + 0.04 * (u(rng) - 0.5),
                                  -car.phi_max_rad, car.phi_max_rad);
    return kin::State{p.x() - lat * std::sin(c.heading_rad(s0)),
                      p.y() + lat * std::cos(c.heading_rad(s0)), h, phi,
                      std::min(v_hi, v_cap) * u(rng)};
  };
  // A car of the fleet is in its lane: a perturbed start whose footprint is not is drawn again.
  const kin::Footprint footprint = kin::Footprint::from(car);
  auto start_in_lane = [&](const tiji::Corridor & c, double s0, double v_hi) {
    for (;;) {
      const kin::State s = start_on(c, s0, v_hi);
      const kin::Trajectory one{kin::TrajectorySample{0.0, s, {}}};
      if (tiji::inside_corridor(one, c, footprint, s0, prm.lane_margin_m)) {
        return s;
      }
    }
  };
  auto any_road = [&]() -> const Road & {
    return roads[static_cast<std::size_t>(u(rng) * roads.size()) % roads.size()];
  };
  auto turn_within = [&](const Road & r, double s_lo, double s_hi) {
    return std::any_of(r.turns.begin(), r.turns.end(), [&](const Road::Turn & t) {
      return t.exit_s_m > s_lo && t.entry_s_m < s_hi && std::abs(t.angle_rad) > kPi / 6;
    });
  };
  std::vector<Case> cases;
  int straight = 0, curve = 0, guard = 0;
  while ((straight < per_category || curve < per_category) && ++guard < 1000000) {
    const Road & r = any_road();
    const tiji::Corridor & c = r.corridor;
    if (c.length_m() < prm.horizon_m + 20.0) {
      continue;
    }
    const double s0 = 5.0 + (c.length_m() - prm.horizon_m - 15.0) * u(rng);
    if (turn_within(r, s0 - 5.0, s0 + prm.horizon_m + 5.0) ||
        std::any_of(r.turns.begin(), r.turns.end(), [&](const Road::Turn & t) {
          return t.exit_s_m > s0 - 5.0 && t.entry_s_m < s0 + prm.horizon_m + 5.0;
        })) {
      continue;
    }
    const bool bent = c.max_abs_curvature_1pm(s0, s0 + prm.horizon_m) >= 0.01;
    int & count = bent ? curve : straight;
    if (count < per_category) {
      ++count;
      const kin::State s = start_in_lane(c, s0, car.v_max_mps);
      cases.push_back({bent ? "curve" : "straight", &c, tiji::make_free_problem(c, s, car, prm, s0)});
    }
  }
  for (int i = 0, tries = 0; i < per_category && ++tries < 1000000;) {
    const Road & r = any_road();
    std::vector<Road::Turn> sharp;
    for (const auto & t : r.turns) {
      if (std::abs(t.angle_rad) > kPi / 6 && t.entry_s_m > 25.0) {
        sharp.push_back(t);
      }
    }
    if (sharp.empty()) {
      continue;
    }
    const Road::Turn & t = sharp[static_cast<std::size_t>(u(rng) * sharp.size()) % sharp.size()];
    const double s0 = t.entry_s_m - 25.0 * u(rng);
    cases.push_back({"turn", &r.corridor,
                     tiji::make_free_problem(r.corridor, start_in_lane(r.corridor, s0, car.v_max_mps), car, prm, s0)});
    ++i;
  }
  for (int i = 0; i < per_category; ++i) {
    const Road & r = any_road();
    const tiji::Corridor & c = r.corridor;
    kin::State s;
    double s0 = 0.0;
    if (i % 2 == 0) {  // stop at the end of the itinerary, from speed
      s0 = c.length_m() - prm.horizon_m * (0.6 + 0.4 * u(rng));
      s = start_in_lane(c, s0, 10.0);
    } else {  // go: from standstill
      s0 = 2.0 + (c.length_m() - prm.horizon_m - 5.0) * u(rng);
      s = start_in_lane(c, s0, 0.0);
      s.v_mps = 0.0;
    }
    cases.push_back({"stop-and-go", &c, tiji::make_free_problem(c, s, car, prm, s0)});
  }
  for (int i = 0, tries = 0; i < per_category && ++tries < 1000000;) {
    const Road & r = any_road();
    const tiji::Corridor & c = r.corridor;
    const double d = 15.0 + 25.0 * u(rng);
    if (c.length_m() < d + 25.0) {
      continue;
    }
    const double s0 = 5.0 + (c.length_m() - d - 15.0) * u(rng);
    const kin::State s = start_in_lane(c, s0, 10.0);
    const double s_start = tiji::progress_on(c, s, s0);
    const double s_target = s_start + d;
    const double v_cap = v_limit(c, s_start, s_target + 5.0);
    const double v_slot = std::min(2.0 + 8.0 * u(rng), v_cap);
    // Slot times: from the shortest feasible one to 1.6 times it (slowed by priority), keeping
    // only those the 1-D profile with 0.8 a_max can meet.
    const double a_f = 0.8 * car.a_max_mps2;
    double t_min = 0.0;
    for (double T = 0.5; T < 60.0; T += 0.05) {
      if (slot_feasible(d, T, s.v_mps, v_slot, a_f, v_cap)) {
        t_min = T;
        break;
      }
    }
    const double t_g = t_min * (1.0 + 0.6 * u(rng));
    if (t_min == 0.0 || s.v_mps > v_cap || !slot_feasible(d, t_g, s.v_mps, v_slot, a_f, v_cap)) {
      continue;
    }
    cases.push_back({"slot (fixed t_g)", &c, tiji::make_fixed_problem(c, s, s_target, t_g, v_slot, car, s0)});
    ++i;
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
  std::string map_path;
  std::vector<std::string> config_files;
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--ompl-budget-ms") && i + 1 < argc) {
      ompl_budget_ms = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--quick")) {
      per_category = 40;
    } else if (!std::strcmp(argv[i], "--no-ompl")) {
      run_ompl = false;
    } else if (!std::strcmp(argv[i], "--map") && i + 1 < argc) {
      map_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--config") && i + 1 < argc) {
      config_files.emplace_back(argv[++i]);
    } else if (!std::strcmp(argv[i], "--set") && i + 1 < argc) {
      overrides.emplace_back(argv[++i]);
    } else {
      std::printf("usage: bench_tiji [--map FILE.osm] [--ompl-budget-ms MS] [--quick] [--no-ompl]\n"
                  "                  [--config FILE.yaml] [--set vehicle.*|tiji.*=VALUE]...\n"
                  "Without --map: %s/krems.osm if present, else hand-built corridors.\n"
                  "Car and planner parameters: the vehicle.* and tiji.* keys (docs/CONFIG.md).\n",
                  SHARED_MAPS_DIR);
      return std::strcmp(argv[i], "--help") ? 2 : 0;
    }
  }
  kin::CarParams car;
  tiji::Params prm;
  try {
    const coopnav::config::Config cfg = coopnav::config::Config::load(config_files, overrides);
    car = coopnav::runtime::car_params(cfg);
    prm = coopnav::runtime::tiji_params(cfg);
  } catch (const coopnav::config::ConfigError & e) {
    std::fprintf(stderr, "bench_tiji: %s\n", e.what());
    return 2;
  }
  if (map_path.empty() && std::filesystem::exists(std::string(SHARED_MAPS_DIR) + "/krems.osm")) {
    map_path = std::string(SHARED_MAPS_DIR) + "/krems.osm";
  }
  int left_out = 0;
  const std::vector<Road> roads =
    map_path.empty() ? hand_built_roads() : krems_roads(map_path, car, left_out);
  const std::vector<Case> cases = make_cases(roads, car, prm, per_category);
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
  std::printf("%zu problems (seed 20261213) along %s, car: L=%.2f m v_max=%.1f m/s a_max=%.1f m/s^2 "
              "phi_max=%.2f rad zeta_max=%.2f rad/s, Tiji dt=%.2f s eps=%.1f i_max=%d\n\n",
              cases.size(),
              map_path.empty() ? "hand-built corridors (no map found)"
                               : (std::to_string(roads.size()) + " fleet itineraries of " + map_path + " (" +
                                  std::to_string(left_out) + " needing a U-turn left out)").c_str(),
              car.wheelbase_m, car.v_max_mps, car.a_max_mps2, car.phi_max_rad,
              car.zeta_max_radps, prm.dt_s, prm.epsilon, prm.i_max);
  print_table(ordered);
  return 0;
}
