#ifndef COOPNAV__RUNTIME__FLEET_HPP_
#define COOPNAV__RUNTIME__FLEET_HPP_

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "coopnav/config/config.hpp"
#include "coopnav/core/sim_clock.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/middleware/wakeup.hpp"
#include "coopnav/scenario/obstacles.hpp"
#include "coopnav/scenario/scenario.hpp"

namespace coopnav::runtime
{

/// The run as every process sees it: the city and everybody's trip, derived from the same
/// configuration (map, fleet.*) so that no process has to be told the others' plans.
struct Fleet
{
  std::unique_ptr<map::CityMap> city;
  std::vector<scenario::Trip> trips;
  std::vector<scenario::StaticObstacle> obstacles;  ///< obstacles.*: the ground truth
};

/// Loads the map, draws the trips and places the static obstacles. \throws config::ConfigError
/// naming `map`, `fleet.*` or `obstacles.*`
/// when the map cannot be loaded or the fleet cannot be placed on it (exit code 2).
Fleet load_fleet(const config::Config & cfg);

/// How many owner ids the fleet has: the fleet.infrastructure owners, then the
/// fleet.standby_owners standbys (ids 0 .. count - 1). Heartbeats from any other id are foreign.
std::uint32_t owner_id_count(const config::Config & cfg);

/// Paces a loop in simulation time: each next() sleeps until the next tick of the fleet
/// clock (or a stop request) and returns the simulation time then. Ticks fall at
/// (k + phase) / rate_hz: every vehicle ticks at phase 0, all at once, and a process that
/// must not queue behind them for the CPU ticks between (the owners). If the process falls
/// behind, ticks are skipped rather than queued, and missed() counts them: those due from
/// sim time 0 on, the run (deploy/fleet starts every process before the epoch, and ticks
/// skipped while the fleet discovers itself are counted apart, missed_before_start()).
class SimTicker
{
public:
  /// One fall behind: at the tick due at `at_s` (sim s) the loop was `ticks` ticks late.
  struct Miss
  {
    double at_s;
    std::uint64_t ticks;
  };

  /// \throws std::invalid_argument unless 0 <= phase < 1.
  SimTicker(const core::SimClock & clock, double rate_hz, double phase = 0.0);
  double next();
  /// next(), but returns nullopt as soon as `wakeup` fires before the tick: the loop answers
  /// what woke it and waits again (the tick stays due, and misses are counted as in next()).
  std::optional<double> next_or(mw::Wakeup & wakeup);
  double period_s() const { return period_s_; }
  std::uint64_t missed() const { return missed_; }
  std::uint64_t missed_before_start() const { return missed_before_start_; }
  /// Every fall behind, in order (the first kMaxMissesKept): tells a fleet whose misses come
  /// in bursts shared by many processes (the machine) from a loop that is slow on its own.
  const std::vector<Miss> & misses() const { return misses_; }
  static constexpr std::size_t kMaxMissesKept = 4096;

private:
  /// Skips (and counts) the ticks the loop is too late for; the wall instant of the one due.
  std::chrono::steady_clock::time_point catch_up();

  const core::SimClock & clock_;
  double period_s_;
  double next_s_;
  std::uint64_t missed_{0};
  std::uint64_t missed_before_start_{0};
  std::vector<Miss> misses_;
};

/// Writes `j` to run.out_dir/<relative_path> (creating folders); no-op without out_dir.
void write_output(const config::Config & cfg, const std::string & relative_path,
                  const nlohmann::json & j);

}  // namespace coopnav::runtime

#endif  // COOPNAV__RUNTIME__FLEET_HPP_
