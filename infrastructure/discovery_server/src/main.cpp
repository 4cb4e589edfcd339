// coopnav-discovery-server: the Fast DDS discovery server of a fleet (dds.fastdds_discovery).
// Its participant is a SERVER by the profile deploy/fleet gives it (fleetlib.as_discovery_server);
// every other participant of the fleet is its client and exchanges its participant and endpoint
// announcements with it only. It has no endpoints of its own and publishes nothing.
//
// A process of its own rather than Fast's fast-discovery-server tool, which serves domain 0
// only (Fast DDS 2.9 creates its participant in domain 0; clients in domain 37 were never
// matched), and rather than a role of the observer, which reads every state of the fleet and
// makes a new participant when it rejoins: the server must neither wait behind that work nor
// change its identity.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <string>

#include "coopnav/runtime/process.hpp"

namespace
{
using namespace coopnav;

int run_discovery_server(const config::Config & cfg)
{
  const auto participant_config =
    runtime::participant_config(cfg, "discovery-server", runtime::Role::Tool, 0);
  if (participant_config.vendor != mw::Vendor::FastDds) {
    throw config::ConfigError("dds.vendor must be fastdds: this is a Fast DDS discovery server (got " +
                              std::string(mw::to_string(participant_config.vendor)) + ")");
  }
  if (participant_config.fastdds_profiles_file == mw::kBuiltinProfile ||
      participant_config.fastdds_profiles_file.empty()) {
    throw config::ConfigError(
      "dds.fastdds_profiles must name a server profile (deploy/fleet writes DIR/dds/fastdds-server.xml); "
      "the built-in profile is a simple-discovery participant");
  }
  const auto participant = mw::make_participant(participant_config);
  spdlog::info("discovery server of domain {} up (Fast DDS, profile {})", participant_config.domain_id,
               participant_config.fastdds_profiles_file);
  while (!runtime::stop_requested()) {
    runtime::sleep_until(std::chrono::steady_clock::now() + std::chrono::seconds(1));
  }
  spdlog::info("stopping");
  return runtime::kExitOk;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"coopnav-discovery-server: the Fast DDS discovery server of a fleet whose processes all use "
               "Fast DDS (dds.fastdds_discovery; deploy/fleet starts it first, with the server profile it "
               "writes, DIR/dds/fastdds-server.xml, in dds.fastdds_profiles). It has no endpoints of its own. "
               "Runs until SIGINT/SIGTERM.\nExit codes: 0 stopped cleanly, 2 bad configuration, "
               "3 runtime error."};
  return coopnav::runtime::run_process("coopnav-discovery-server", app, argc, argv, run_discovery_server);
}
