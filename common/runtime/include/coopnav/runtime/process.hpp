#ifndef COOPNAV__RUNTIME__PROCESS_HPP_
#define COOPNAV__RUNTIME__PROCESS_HPP_

#include <CLI/CLI.hpp>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/config/config.hpp"
#include "coopnav/core/sim_clock.hpp"
#include "coopnav/middleware/make_participant.hpp"
#include "coopnav/middleware/wakeup.hpp"

namespace coopnav::runtime
{

/// Exit codes shared by every coopnav executable (deploy scripts and tests rely on them).
enum ExitCode : int
{
  kExitOk = 0,
  kExitFailure = 1,       ///< the run failed (e.g. a collision, a vehicle did not arrive)
  kExitConfigError = 2,   ///< bad command line or configuration; nothing was started
  kExitRuntimeError = 3,  ///< an unexpected error after start-up (logged)
};

/// What every executable takes on its command line besides its own options.
struct StandardOptions
{
  std::vector<std::string> config_files;
  std::vector<std::string> sets;
  bool print_config{false};
};

/// The body of a process: gets the validated configuration, returns the exit code.
using ProcessBody = std::function<int(const config::Config&)>;

/// Runs a coopnav executable: parses `app` plus the standard options (--config, --set,
/// --print-config, --help), loads the configuration (defaults < files < COOPNAV_DDS_VENDOR
/// < --set), sets up spdlog (name, log.level) and SIGINT/SIGTERM handling, then calls body.
/// Bad input prints one line "<name>: <cause>" and returns kExitConfigError.
int run_process(const std::string& name, CLI::App& app, int argc, char** argv, const ProcessBody& body);

/// True once SIGINT or SIGTERM arrived; main loops poll it and return cleanly.
bool stop_requested();
/// Sleeps until `wall_deadline` or until a stop is requested, whichever first.
void sleep_until(std::chrono::steady_clock::time_point wall_deadline);
/// The same, but true as soon as `wakeup` fires first.
bool sleep_until(std::chrono::steady_clock::time_point wall_deadline, mw::Wakeup & wakeup);

/// The fleet clock from fleet.epoch_unix_s (0 = now) and fleet.time_scale.
core::SimClock make_clock(const config::Config& cfg);

/// Which side of the system a process is on; decides its vendor under dds.vendor=mixed.
enum class Role
{
  Vehicle,
  Infrastructure,
  Observer,
  Tool,
};

/// The vendor this process uses: dds.vendor, or under `mixed` by role and index (even
/// vehicle/infrastructure index -> Fast DDS, odd -> Cyclone DDS, observer -> Cyclone DDS).
mw::Vendor resolve_vendor(const config::Config& cfg, Role role, int index);

/// Participant settings from the configuration (vendor, domain, profiles, faults); the
/// fault seed is mixed with role and index so processes draw independent fault streams.
mw::ParticipantConfig participant_config(const config::Config& cfg, const std::string& name, Role role, int index);

/// Writes this process's traffic counters to run.out_dir/stats/<name>.json (if out_dir set).
void write_traffic_stats(const config::Config& cfg, const std::string& name, mw::Vendor vendor,
                         const mw::TrafficStats& stats);

}  // namespace coopnav::runtime

#endif  // COOPNAV__RUNTIME__PROCESS_HPP_
