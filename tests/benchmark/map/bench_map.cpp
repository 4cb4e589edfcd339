// City model benchmark: A* and D* Lite on Krems (median / p99 over 10k random queries), and
// import time and peak memory for every map in shared/maps. Timings are reported, never asserted.
//
// Usage: bench_map [queries=10000] [maps_dir=SHARED_MAPS_DIR]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "coopnav/map/city_map.hpp"
#include "coopnav/routing/dstar_lite.hpp"
#include "coopnav/routing/routing.hpp"

namespace
{

using Clock = std::chrono::steady_clock;

double us_since(Clock::time_point t0)
{
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

double percentile(std::vector<double> v, double q)
{
  if (v.empty()) {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

/// VmRSS or VmHWM of this process [kB].
long status_kb(const char * key)
{
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) {
      return std::atol(line.c_str() + std::string(key).size() + 1);
    }
  }
  return -1;
}

struct ImportResult
{
  double median_ms{0};
  long peak_delta_kb{0};
  long nodes{0};
  long edges{0};
};

/// Imports `spec` in a child process so each map's peak memory is its own.
bool measure_import(const std::string & spec, ImportResult & out)
{
  int fds[2];
  if (pipe(fds) != 0) {
    return false;
  }
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    ImportResult r;
    const long before = status_kb("VmRSS:");
    try {
      const coopnav::map::CityMap first = coopnav::map::load_city(spec);
      r.peak_delta_kb = status_kb("VmHWM:") - before;
      r.nodes = static_cast<long>(first.tg().num_nodes());
      r.edges = static_cast<long>(first.tg().num_edges());
      std::vector<double> ms;
      for (int i = 0; i < 7; ++i) {
        const auto t0 = Clock::now();
        const coopnav::map::CityMap again = coopnav::map::load_city(spec);
        ms.push_back(us_since(t0) / 1000.0);
      }
      r.median_ms = percentile(ms, 0.5);
    } catch (const std::exception & e) {
      std::cerr << e.what() << "\n";
      _exit(1);
    }
    const ssize_t n = write(fds[1], &r, sizeof(r));
    _exit(n == static_cast<ssize_t>(sizeof(r)) ? 0 : 1);
  }
  close(fds[1]);
  const ssize_t n = read(fds[0], &out, sizeof(out));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return n == static_cast<ssize_t>(sizeof(out)) && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void row(const char * what, const std::vector<double> & us, const std::vector<double> & exp)
{
  std::printf("| %-44s | %7zu | %9.1f | %9.1f | %9.1f | %9.0f | %9.0f |\n", what, us.size(),
              percentile(us, 0.5), percentile(us, 0.99),
              us.empty() ? 0.0 : *std::max_element(us.begin(), us.end()), percentile(exp, 0.5),
              percentile(exp, 0.99));
}

}  // namespace

int main(int argc, char ** argv)
{
  const int queries = argc > 1 ? std::atoi(argv[1]) : 10000;
  const std::string maps_dir = argc > 2 ? argv[2] : SHARED_MAPS_DIR;
  const std::string krems = maps_dir + "/krems.osm";
  if (!std::filesystem::exists(krems)) {
    std::cerr << "krems.osm not found in " << maps_dir << "\n";
    return 1;
  }

  // Import.
  std::vector<std::string> specs;
  for (const auto & entry : std::filesystem::directory_iterator(maps_dir)) {
    if (entry.is_regular_file()) {
      specs.push_back(entry.path().string());
    }
  }
  std::sort(specs.begin(), specs.end());
  specs.push_back("grid:10x10");
  specs.push_back("grid:50x50");
  std::printf("## Import (median of 7 loads; peak RSS growth of a fresh process during one load)\n\n");
  std::printf("| %-40s | %8s | %8s | %10s | %12s |\n", "map", "TG nodes", "TG edges", "time [ms]",
              "peak [MiB]");
  std::printf("|%s|%s|%s|%s|%s|\n", std::string(42, '-').c_str(), std::string(10, '-').c_str(),
              std::string(10, '-').c_str(), std::string(12, '-').c_str(), std::string(14, '-').c_str());
  for (const auto & spec : specs) {
    ImportResult r;
    if (!measure_import(spec, r)) {
      std::printf("| %-40s | failed |\n", spec.c_str());
      continue;
    }
    const std::string name = std::filesystem::path(spec).filename().string();
    std::printf("| %-40s | %8ld | %8ld | %10.2f | %12.2f |\n", name.c_str(), r.nodes, r.edges,
                r.median_ms, static_cast<double>(r.peak_delta_kb) / 1024.0);
  }

  // Routing on Krems.
  const coopnav::map::CityMap city = coopnav::map::load_city(krems);
  const auto & tg = city.tg();
  std::mt19937 rng(42);
  std::uniform_int_distribution<std::uint32_t> node(0, static_cast<std::uint32_t>(tg.num_nodes() - 1));
  std::vector<double> t_astar, t_dijkstra, t_initial, t_replan_block, t_astar_block, t_replan_move;
  std::vector<double> x_astar, x_dijkstra, x_initial, x_replan_block, x_astar_block, x_replan_move;
  coopnav::routing::SearchStats stats;
  for (int q = 0; q < queries; ++q) {
    const std::uint32_t s = node(rng);
    const std::uint32_t g = node(rng);
    auto t0 = Clock::now();
    const auto ra = coopnav::routing::astar(tg, s, g, nullptr, &stats);
    t_astar.push_back(us_since(t0));
    x_astar.push_back(static_cast<double>(stats.expansions));
    t0 = Clock::now();
    const auto rd = coopnav::routing::dijkstra(tg, s, g, nullptr, &stats);
    t_dijkstra.push_back(us_since(t0));
    x_dijkstra.push_back(static_cast<double>(stats.expansions));

    coopnav::routing::DStarLite d(tg, s, g);
    t0 = Clock::now();
    const auto r0 = d.plan();
    t_initial.push_back(us_since(t0));
    x_initial.push_back(static_cast<double>(d.last_expansions()));
    if (!r0 || r0->edges.empty()) {
      continue;
    }
    // A lane on the current route becomes blocked: repair.
    const std::uint32_t e = r0->edges[rng() % r0->edges.size()];
    d.set_edge_blocked(e, true);
    t0 = Clock::now();
    const auto r1 = d.plan();
    t_replan_block.push_back(us_since(t0));
    x_replan_block.push_back(static_cast<double>(d.last_expansions()));
    t0 = Clock::now();
    const auto r1_fresh = coopnav::routing::astar(tg, s, g, &d.blockage(), &stats);
    t_astar_block.push_back(us_since(t0));
    x_astar_block.push_back(static_cast<double>(stats.expansions));
    if (r1.has_value() != r1_fresh.has_value() ||
        (r1 && std::abs(r1->cost_m - r1_fresh->cost_m) > 1e-6)) {
      std::cerr << "D* Lite and A* disagree on " << s << " -> " << g << "\n";
      return 1;
    }
    // Drive one crossroad on, then another lane ahead is blocked.
    if (r1 && r1->nodes.size() > 2) {
      d.move_start(r1->nodes[1]);
      d.set_edge_blocked(r1->edges[1 + rng() % (r1->edges.size() - 1)], true);
      t0 = Clock::now();
      (void)d.plan();
      t_replan_move.push_back(us_since(t0));
      x_replan_move.push_back(static_cast<double>(d.last_expansions()));
    }
  }
  std::printf("\n## Routing on krems.osm (%zu TG nodes, %zu TG edges), %d random queries [us]\n\n",
              tg.num_nodes(), tg.num_edges(), queries);
  std::printf("| %-44s | %7s | %9s | %9s | %9s | %9s | %9s |\n", "query", "n", "median", "p99",
              "max", "exp. med", "exp. p99");
  std::printf("|%s|%s|%s|%s|%s|%s|%s|\n", std::string(46, '-').c_str(), std::string(9, '-').c_str(),
              std::string(11, '-').c_str(), std::string(11, '-').c_str(), std::string(11, '-').c_str(),
              std::string(11, '-').c_str(), std::string(11, '-').c_str());
  row("A* query", t_astar, x_astar);
  row("Dijkstra query (reference)", t_dijkstra, x_dijkstra);
  row("D* Lite initial plan", t_initial, x_initial);
  row("D* Lite replan, lane on route blocked", t_replan_block, x_replan_block);
  row("A* from scratch, same blocking", t_astar_block, x_astar_block);
  row("D* Lite replan, start moved + lane blocked", t_replan_move, x_replan_move);
  std::printf("\n(exp. = vertex expansions; D* Lite counts every vertex popped, A* every node closed)\n");
  return 0;
}
