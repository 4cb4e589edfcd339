// SDL escape benchmark (W5): seeded blocking situations on a straight two-lane street. A box
// (parked car, skip) covers part of the right lane 10-22 m ahead of a car at 0-6 m/s; the car
// scans it (3 scans while approaching), builds its OctoMap grid, and asks OMPL's control
// planner (RRT, then SST) for an escape to the right lane 8 m past the box (and, with
// --goal-along, anywhere on that stretch of it), each candidate state checked against the grid
// and the street's edges. The defaults are the vehicle's (deploy/config/default.yaml escape.*:
// 0.2 s budget, a 10 m goal stretch, 0.2 rad, any speed). Reported per planner: success
// (exact solution within the budget), time median / p90 / p99, and ground-truth checks of
// every solution (footprint against the true box, every bound at every step). Also the cost
// of one scan, one grid insertion and one swept-footprint query.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "coopnav/escape/kinodynamic_planner.hpp"
#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/occupancy/occupancy_grid.hpp"
#include "coopnav/sensing/range_sensor.hpp"

namespace
{
using namespace coopnav;
using Clock = std::chrono::steady_clock;

constexpr double kLaneWidthM = 3.5;  // right lane y in [-3.5, 0], left lane y in [0, 3.5]
constexpr double kGridMarginM = 0.3;

struct Case
{
  kinematics::State start;
  sensing::Shape box;
  double box_end_x{0.0};
};

std::vector<Case> make_cases(int n, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ahead(10.0, 22.0), length(3.0, 6.0), top(-1.6, 0.2),
    speed(0.0, 6.0);
  std::vector<Case> out;
  for (int k = 0; k < n; ++k) {
    Case c;
    c.start = {0.0, -0.5 * kLaneWidthM, 0.0, 0.0, speed(rng)};
    const double x0 = c.start.x_m + 3.2 + ahead(rng);
    const double len = length(rng);
    const double y1 = top(rng);  // the box reaches from the kerb (-3.5) up to y1
    c.box = sensing::box({x0 + 0.5 * len, 0.5 * (-kLaneWidthM + y1)}, 0.0, len, y1 + kLaneWidthM);
    c.box_end_x = x0 + len;
    out.push_back(c);
  }
  return out;
}

double pct(std::vector<double> v, double q)
{
  if (v.empty()) {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)];
}

double ms_since(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"bench_escape: SDL escape planning (range sensor -> OctoMap -> OMPL control "
               "planner) over seeded blocking situations; prints Markdown tables"};
  int cases = 200;
  double budget_ms = 200.0;  // escape.solve_time_s
  unsigned seed = 1;
  app.add_option("--cases", cases, "blocking situations")->check(CLI::PositiveNumber);
  app.add_option("--budget-ms", budget_ms, "OMPL solve budget per problem")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the situations and of OMPL");
  sensing::RangeSensorParams sensor_params;
  occupancy::GridParams grid_params;
  escape::EscapeParams escape_params;
  escape_params.goal_heading_tolerance_rad = 0.2;  // escape.goal_heading_tolerance_rad
  escape_params.goal_speed_tolerance_mps = 6.0;    // escape.goal_speed_tolerance_mps
  app.add_option("--rays", sensor_params.rays, "sensor rays");
  app.add_option("--range", sensor_params.range_m, "sensor range [m]");
  app.add_option("--resolution", grid_params.resolution_m, "grid cell [m]");
  app.add_option("--shadow", grid_params.shadow_depth_m, "unknown depth behind a return taken as occupied [m]");
  app.add_option("--clear-range", grid_params.clear_range_m,
                 "rays without a return clear cells up to this distance [m] (0 = the range)");
  app.add_option("--goal-tolerance", escape_params.goal_position_tolerance_m, "goal position tolerance [m]");
  app.add_option("--heading-tolerance", escape_params.goal_heading_tolerance_rad, "goal heading tolerance [rad]");
  app.add_option("--goal-bias", escape_params.goal_bias, "probability of sampling the goal");
  app.add_option("--control-samples", escape_params.control_samples, "controls tried per extension");
  app.add_option("--step", escape_params.propagation_step_s, "OMPL propagation step [s]");
  app.add_option("--max-steps", escape_params.max_control_steps, "longest control duration [steps]");
  app.add_option("--speed-tolerance", escape_params.goal_speed_tolerance_mps, "goal speed tolerance [m/s]");
  double goal_along_m = 10.0;  // escape.goal_stretch_m
  app.add_option("--goal-along", goal_along_m,
                 "the goal region reaches this far along the lane beyond the goal [m] (0 = a point)");
  CLI11_PARSE(app, argc, argv);

  const kinematics::CarParams car;
  const kinematics::Footprint body = kinematics::Footprint::from(car);
  const sensing::RangeSensor sensor(sensor_params);
  const auto situations = make_cases(cases, seed);
  escape::KinodynamicPlanner::set_seed(seed);

  std::vector<double> scan_ms, insert_ms, query_us;
  std::printf("budget %.0f ms, goal tolerance %.2f m / %.2f rad / %.1f m/s, goal bias %.2f, %d controls per extension, step %.2f s, "
              "%d rays over %.0f m, cells %.2f m, shadow %.1f m\n\n",
              budget_ms, escape_params.goal_position_tolerance_m, escape_params.goal_heading_tolerance_rad,
              escape_params.goal_speed_tolerance_mps, escape_params.goal_bias, escape_params.control_samples,
              escape_params.propagation_step_s, sensor_params.rays, sensor_params.range_m,
              grid_params.resolution_m, grid_params.shadow_depth_m);
  std::printf("| planner | cases | success | median ms | p90 ms | p99 ms | truth collisions | bound violations |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto type : {escape::PlannerType::kRrt, escape::PlannerType::kSst}) {
    escape::EscapeParams params = escape_params;
    params.planner = type;
    params.solve_time_s = budget_ms / 1000.0;
    const escape::KinodynamicPlanner planner(car, params);
    std::vector<double> times;
    int ok = 0, truth_hits = 0, bound_violations = 0;
    std::mt19937 rng(seed);
    for (const auto & c : situations) {
      occupancy::OccupancyGrid grid(grid_params);
      for (int k = 0; k < 3; ++k) {
        // The sensor sits at the front bumper, looking ahead.
        const core::Vec2 eye{c.start.x_m - 3.0 + 1.5 * k + 3.2, c.start.y_m};
        auto t0 = Clock::now();
        const auto scan = sensor.scan(eye, 0.0, {c.box}, rng);
        scan_ms.push_back(ms_since(t0));
        t0 = Clock::now();
        grid.insert(scan);
        insert_ms.push_back(ms_since(t0));
      }
      escape::EscapeProblem pb;
      pb.start = c.start;
      pb.goal = {c.box_end_x + 8.0 + 0.8, -0.5 * kLaneWidthM, 0.0, 0.0, std::max(2.0, c.start.v_mps)};
      pb.x_min_m = c.start.x_m - 5.0;
      pb.goal_along_m = goal_along_m;
      pb.x_max_m = pb.goal.x_m + goal_along_m + 10.0;
      pb.y_min_m = -kLaneWidthM;
      pb.y_max_m = kLaneWidthM;
      pb.is_valid = [&](double x, double y, double th) {
        for (const auto & corner : body.corners(x, y, th)) {
          if (std::abs(corner.y()) > kLaneWidthM) {
            return false;  // off the street
          }
        }
        const auto t0 = Clock::now();
        const bool free = !grid.blocked({body, x, y, th}, kGridMarginM);
        query_us.push_back(1000.0 * ms_since(t0));
        return free;
      };
      const auto t0 = Clock::now();
      const auto r = planner.solve(pb);
      times.push_back(ms_since(t0));
      if (!r.success) {
        continue;
      }
      ++ok;
      bool hit = false, violation = false;
      for (const auto & s : r.trajectory) {
        hit = hit || kinematics::footprints_overlap({body, s.state.x_m, s.state.y_m, s.state.theta_rad}, c.box);
        violation = violation || !kinematics::within_bounds(s.state, s.control, car, 1e-9);
      }
      truth_hits += hit ? 1 : 0;
      bound_violations += violation ? 1 : 0;
    }
    std::printf("| %s | %d | %.1f %% | %.1f | %.1f | %.1f | %d | %d |\n",
                type == escape::PlannerType::kRrt ? "OMPL control RRT" : "OMPL control SST", cases,
                100.0 * ok / cases, pct(times, 0.5), pct(times, 0.9), pct(times, 0.99), truth_hits,
                bound_violations);
  }
  std::printf("\n| step | median | p99 |\n|---|---|---|\n");
  std::printf("| range scan (%d rays, %.0f m) | %.3f ms | %.3f ms |\n", sensor.params().rays,
              sensor.params().range_m, pct(scan_ms, 0.5), pct(scan_ms, 0.99));
  std::printf("| OctoMap insertion of one scan | %.3f ms | %.3f ms |\n", pct(insert_ms, 0.5),
              pct(insert_ms, 0.99));
  std::printf("| footprint query against the grid | %.2f us | %.2f us |\n", pct(query_us, 0.5),
              pct(query_us, 0.99));
  return 0;
}
