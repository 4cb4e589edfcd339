#include "coopnav/runtime/process.hpp"

#include "coopnav/runtime/fleet.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

namespace coopnav::runtime
{
namespace
{

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int /*signal*/) { g_stop.store(true); }

void install_stop_handlers()
{
  struct sigaction sa{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void init_logging(const std::string& name, const std::string& level)
{
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%-5l%$ [%n] %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

}  // namespace

bool stop_requested() { return g_stop.load(); }

void sleep_until(std::chrono::steady_clock::time_point wall_deadline)
{
  mw::Wakeup never;
  sleep_until(wall_deadline, never);
}

bool sleep_until(std::chrono::steady_clock::time_point wall_deadline, mw::Wakeup & wakeup)
{
  // Short slices so a stop request is seen within 20 ms.
  while (!stop_requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= wall_deadline) {
      return false;
    }
    if (wakeup.wait_until(std::min(wall_deadline, now + std::chrono::milliseconds(20)))) {
      return true;
    }
  }
  return false;
}

int run_process(const std::string& name, CLI::App& app, int argc, char** argv, const ProcessBody& body)
{
  StandardOptions opts;
  app.add_option("--config", opts.config_files, "YAML configuration file(s) over the built-in defaults, in order");
  app.add_option("--set", opts.sets, "override one key, key=value (repeatable); see docs/CONFIG.md");
  app.add_flag("--print-config", opts.print_config, "print the effective configuration and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": " << e.what() << " (see --help)\n";
    return kExitConfigError;
  }
  std::optional<config::Config> cfg;
  try {
    cfg = config::Config::load(opts.config_files, {});
    if (const char* vendor = std::getenv("COOPNAV_DDS_VENDOR"); vendor != nullptr && *vendor != '\0') {
      const std::string v(vendor);
      if (v != "fastdds" && v != "cyclonedds" && v != "mixed") {
        throw config::ConfigError("COOPNAV_DDS_VENDOR: '" + v + "' is not one of fastdds, cyclonedds, mixed");
      }
      cfg->set("dds.vendor=" + v);
    }
    for (const auto& s : opts.sets) {
      cfg->set(s);
    }
  } catch (const config::ConfigError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return kExitConfigError;
  }
  if (opts.print_config) {
    std::cout << cfg->to_yaml();
    return kExitOk;
  }
  init_logging(name, cfg->get_string("log.level"));
  install_stop_handlers();
  try {
    return body(*cfg);
  } catch (const config::ConfigError& e) {
    // Found after start-up (map, ids): the same one line as for a bad --set.
    spdlog::default_logger()->flush();
    std::cerr << name << ": " << e.what() << "\n";
    return kExitConfigError;
  } catch (const std::exception& e) {
    spdlog::critical("stopped by an error: {}", e.what());
    return kExitRuntimeError;
  }
}

core::SimClock make_clock(const config::Config& cfg)
{
  double epoch = cfg.get_double("fleet.epoch_unix_s");
  if (epoch <= 0.0) {
    epoch = core::SimClock::wall_now_unix_s();
  }
  return core::SimClock(epoch, cfg.get_double("fleet.time_scale"));
}

mw::Vendor resolve_vendor(const config::Config& cfg, Role role, int index)
{
  const std::string v = cfg.get_string("dds.vendor");
  if (v != "mixed") {
    return mw::parse_vendor(v);
  }
  if (role == Role::Observer) {
    return mw::Vendor::CycloneDds;
  }
  return index % 2 == 0 ? mw::Vendor::FastDds : mw::Vendor::CycloneDds;
}

mw::ParticipantConfig participant_config(const config::Config& cfg, const std::string& name, Role role, int index)
{
  mw::ParticipantConfig pc;
  pc.vendor = resolve_vendor(cfg, role, index);
  pc.domain_id = static_cast<int>(cfg.get_int("dds.domain_id"));
  pc.name = name;
  pc.fastdds_profiles_file = cfg.get_string("dds.fastdds_profiles");
  pc.cyclonedds_uri = cfg.get_string("dds.cyclonedds_uri");
  mw::FaultConfig& f = pc.faults;
  f.drop = cfg.get_double("faults.drop");
  const auto delay = cfg.get_doubles("faults.delay_ms");
  f.delay_min_ms = delay[0];
  f.delay_max_ms = delay[1];
  f.duplicate = cfg.get_double("faults.duplicate");
  f.reorder = cfg.get_double("faults.reorder");
  f.topics = cfg.get_strings("faults.topics");
  f.seed = static_cast<std::uint64_t>(cfg.get_int("faults.seed")) * 1000003ull +
           static_cast<std::uint64_t>(role) * 65536ull + static_cast<std::uint64_t>(index);
  return pc;
}

void write_traffic_stats(const config::Config& cfg, const std::string& name, mw::Vendor vendor,
                         const mw::TrafficStats& stats)
{
  nlohmann::json j;
  j["process"] = name;
  j["vendor"] = mw::to_string(vendor);
  for (const auto& [topic, c] : stats) {
    j["topics"][topic] = {{"sent", c.sent},           {"write_errors", c.write_errors}, {"received", c.received},
                          {"delivered", c.delivered}, {"dropped", c.dropped},           {"delayed", c.delayed},
                          {"duplicated", c.duplicated}, {"reordered", c.reordered},     {"invalid", c.invalid}};
  }
  write_output(cfg, "stats/" + name + ".json", j);
}

}  // namespace coopnav::runtime
