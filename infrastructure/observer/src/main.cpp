// coopnav-observer: listens to every topic, checks footprint collisions on the broadcast
// states, and records the run (observer.json, trace.jsonl). It never publishes.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/observer/collision_monitor.hpp"
#include "coopnav/runtime/fleet.hpp"
#include "coopnav/runtime/locality.hpp"
#include "coopnav/runtime/process.hpp"

namespace
{
using namespace coopnav;

const char * state_name(wire::LayerState s)
{
  switch (s) {
    case wire::LayerState::STATE_FREE: return "free";
    case wire::LayerState::STATE_COORDINATION_CROSSING: return "crossing";
    case wire::LayerState::STATE_COORDINATION_PLATOONING: return "platooning";
    case wire::LayerState::STATE_DODGE: return "dodge";
    case wire::LayerState::STATE_END: return "end";
  }
  return "?";
}

int run_observer(const config::Config & cfg)
{
  runtime::Fleet fleet = runtime::load_fleet(cfg);
  const std::optional<runtime::Locality> loc = runtime::load_locality(cfg, *fleet.city);
  auto participant =
    mw::make_participant(runtime::participant_config(cfg, "observer", runtime::Role::Observer, 0));
  spdlog::info("watching {} vehicles on {}, vendor {}", fleet.trips.size(), cfg.get_string("map"),
               mw::to_string(participant->vendor()));
  // The one reader of the whole fleet: every tile with a road (docs/ARCHITECTURE.md).
  const mw::EndpointOptions everywhere{runtime::partitions_of(
    loc, loc ? locality::road_tiles(*fleet.city, loc->tiling, 10.0) : std::set<locality::Tile>{})};
  if (loc) {
    spdlog::info("locality: reads all {} road tiles of {} m", everywhere.partitions.size(),
                 loc->tiling.tile_m());
  }
  mw::Subscription<wire::VehicleState> states(*participant, everywhere);
  mw::Subscription<wire::RouteAnnouncement> routes(*participant, everywhere);
  mw::Subscription<wire::CoordinationOrder> orders(*participant);
  mw::Subscription<wire::CoordinationAck> acks(*participant);
  mw::Subscription<wire::SlotAssignment> slots(*participant);
  mw::Subscription<wire::Release> releases(*participant);
  mw::Subscription<wire::CrossroadOwnership> ownership(*participant);

  std::ofstream trace;
  const std::string out_dir = cfg.get_string("run.out_dir");
  if (!out_dir.empty() && cfg.get_bool("observer.trace")) {
    std::filesystem::create_directories(out_dir);
    trace.open(std::filesystem::path(out_dir) / "trace.jsonl");
  }
  observer::CollisionMonitor monitor(cfg.get_double("observer.collision_margin_m"));
  const core::SimClock clock = runtime::make_clock(cfg);
  runtime::SimTicker ticker(clock, 2.0 * cfg.get_double("fleet.state_rate_hz"));
  std::set<std::uint32_t> seen, ended, owners;
  std::uint64_t n_states = 0, n_orders = 0, n_acks = 0, n_slots = 0, n_releases = 0, n_routes = 0;
  double first_t = 0.0, last_t = 0.0;
  while (!runtime::stop_requested()) {
    const double now = ticker.next();
    for (const auto & s : states.take()) {
      ++n_states;
      if (!monitor.update(s)) {
        continue;
      }
      if (seen.insert(s.vehicle_id).second && seen.size() == 1) {
        first_t = s.stamp_s;
      }
      last_t = std::max(last_t, s.stamp_s);
      if (s.state == wire::LayerState::STATE_END && ended.insert(s.vehicle_id).second) {
        spdlog::debug("vehicle {} ended at t={:.2f}", s.vehicle_id, s.stamp_s);
      }
      if (trace.is_open()) {
        trace << nlohmann::json{{"t", s.stamp_s}, {"id", s.vehicle_id},
                                {"kind", s.kind == wire::VehicleKind::KIND_AGENT ? "agent" : "dynamic"},
                                {"state", state_name(s.state)}, {"x", s.x_m}, {"y", s.y_m},
                                {"theta", s.theta_rad}, {"v", s.v_mps}, {"s", s.s_m},
                                {"crossroad", s.crossroad_id == wire::kNone ? -1 : static_cast<long>(s.crossroad_id)}}
                   .dump()
              << "\n";
      }
    }
    n_routes += routes.take().size();
    n_orders += orders.take().size();
    n_acks += acks.take().size();
    n_slots += slots.take().size();
    n_releases += releases.take().size();
    for (const auto & h : ownership.take()) {
      if (owners.insert(h.owner_id).second) {
        spdlog::info("owner {} announces {} crossroads", h.owner_id, h.crossroads.size());
      }
    }
    for (const auto & c : monitor.check(now)) {
      spdlog::error("COLLISION at t={:.2f} s: vehicle {} at ({:.1f}, {:.1f}) and vehicle {} at ({:.1f}, {:.1f})",
                    c.t_s, c.a, c.ax_m, c.ay_m, c.b, c.bx_m, c.by_m);
    }
  }
  nlohmann::json collisions = nlohmann::json::array();
  for (const auto & c : monitor.collisions()) {
    collisions.push_back({{"t_s", c.t_s}, {"a", c.a}, {"b", c.b}, {"a_xy", {c.ax_m, c.ay_m}},
                          {"b_xy", {c.bx_m, c.by_m}}, {"involves_agent", c.involves_agent}});
  }
  nlohmann::json j = {{"vendor", mw::to_string(participant->vendor())},
                      {"vehicles_seen", seen.size()},
                      {"vehicles_ended_seen", ended.size()},
                      {"max_on_road", monitor.max_on_road()},
                      {"owners_seen", owners.size()},
                      {"states", n_states},
                      {"routes", n_routes},
                      {"orders", n_orders},
                      {"acks", n_acks},
                      {"slot_assignments", n_slots},
                      {"releases", n_releases},
                      {"first_state_t_s", first_t},
                      {"last_state_t_s", last_t},
                      {"collisions", monitor.collisions().size()},
                      {"collision_list", collisions}};
  runtime::write_output(cfg, "observer.json", j);
  runtime::write_traffic_stats(cfg, "observer", participant->vendor(), participant->stats());
  spdlog::info("stopping: {} vehicles seen, {} ended, {} collisions", seen.size(), ended.size(),
               monitor.collisions().size());
  return runtime::kExitOk;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"coopnav-observer: records a run from outside the cars. Checks footprint collisions "
               "on every broadcast state and writes observer.json and trace.jsonl to run.out_dir. "
               "Runs until SIGINT/SIGTERM.\nExit codes: 0 stopped cleanly, 2 bad configuration, "
               "3 runtime error."};
  return coopnav::runtime::run_process("coopnav-observer", app, argc, argv, run_observer);
}
