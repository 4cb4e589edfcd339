// coopnav-observer: listens to every topic, checks footprint collisions on the broadcast
// states, and records the run (observer.json, trace.jsonl, protocol.jsonl). It never publishes.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <map>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/observer/collision_monitor.hpp"
#include "coopnav/runtime/fleet.hpp"
#include "coopnav/runtime/locality.hpp"
#include "coopnav/runtime/process.hpp"
#include "coopnav/runtime/rejoining.hpp"

namespace
{
using namespace coopnav;

/// Every DDS entity of the observer, made anew (participant included) when it rejoins after
/// standing still (runtime::Rejoining says why): a dropped observer that is never given its
/// peers' writers back records nothing, and "0 collisions" says nothing.
struct Endpoints
{
  Endpoints(mw::ParticipantPtr p, const mw::EndpointOptions & everywhere)
  : participant(std::move(p)), states(*participant, everywhere), routes(*participant, everywhere),
    orders(*participant, everywhere), acks(*participant), slots(*participant, everywhere),
    releases(*participant),
    ownership(*participant)
  {
  }

  mw::ParticipantPtr participant;
  mw::Subscription<wire::VehicleState> states;
  mw::Subscription<wire::RouteAnnouncement> routes;
  mw::Subscription<wire::CoordinationOrder> orders;
  mw::Subscription<wire::CoordinationAck> acks;
  mw::Subscription<wire::SlotAssignment> slots;
  mw::Subscription<wire::Release> releases;
  mw::Subscription<wire::CrossroadOwnership> ownership;
};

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
  const auto participant_config = runtime::participant_config(cfg, "observer", runtime::Role::Observer, 0);
  auto participant = mw::make_participant(participant_config);
  spdlog::info("watching {} vehicles on {}, vendor {}", fleet.trips.size(), cfg.get_string("map"),
               mw::to_string(participant->vendor()));
  // The one reader of the whole fleet: every tile (docs/ARCHITECTURE.md), by one wildcard.
  const mw::EndpointOptions everywhere{loc ? std::vector<std::string>{locality::Tiling::all_tiles()}
                                           : std::vector<std::string>{}};
  if (loc) {
    spdlog::info("locality: reads every tile of {} m (partition '{}')", loc->tiling.tile_m(),
                 locality::Tiling::all_tiles());
  }
  runtime::Rejoining<Endpoints> ep(participant_config, std::move(participant), [&](mw::ParticipantPtr p) {
    return std::make_unique<Endpoints>(std::move(p), everywhere);
  });

  std::ofstream trace, protocol;
  const std::string out_dir = cfg.get_string("run.out_dir");
  if (!out_dir.empty() && cfg.get_bool("observer.trace")) {
    std::filesystem::create_directories(out_dir);
    trace.open(std::filesystem::path(out_dir) / "trace.jsonl");
    protocol.open(std::filesystem::path(out_dir) / "protocol.jsonl");
  }
  // One line per coordination message heard: what went over the wire, for tests and replay.
  // t is the observer's sim time at reception; stamp_s is the sender's.
  auto record = [&protocol](double t_s, const char * topic, nlohmann::json j) {
    if (protocol.is_open()) {
      j["t"] = t_s;
      j["topic"] = topic;
      protocol << j.dump() << "\n";
    }
  };
  observer::CollisionMonitor monitor(cfg.get_double("observer.collision_margin_m"));
  {
    std::vector<kinematics::PlacedFootprint> obstacles;
    for (const auto & o : fleet.obstacles) {
      // Centred boxes, as the vehicles' sensors see them (sensing::box).
      obstacles.push_back({kinematics::Footprint{o.length_m, o.width_m, 0.5 * o.length_m},
                           o.centre.x(), o.centre.y(), o.heading_rad});
    }
    monitor.set_obstacles(std::move(obstacles));
    // The ground truth beside the trace, for the viewer (deploy/lib/viewer.py reads it).
    nlohmann::json boxes = nlohmann::json::array();
    for (const auto & o : fleet.obstacles) {
      boxes.push_back({{"id", o.id}, {"x", o.centre.x()}, {"y", o.centre.y()},
                       {"theta", o.heading_rad}, {"length_m", o.length_m}, {"width_m", o.width_m},
                       {"tg_edge", o.tg_edge}, {"kind", o.closure ? "closure" : "parked"}});
    }
    if (!fleet.obstacles.empty()) {
      runtime::write_output(cfg, "static_obstacles.json", boxes);
    }
  }
  const core::SimClock clock = runtime::make_clock(cfg);
  runtime::SimTicker ticker(clock, 2.0 * cfg.get_double("fleet.state_rate_hz"));
  std::set<std::uint32_t> seen, ended, owners;
  // Vehicles on the road that fell silent (crashed process, lost link): states come at
  // fleet.state_rate_hz, so a second without one is a lost liveliness, not a dropped sample.
  constexpr double kSilentAfterS = 1.0;
  std::map<std::uint32_t, double> last_heard;
  std::set<std::uint32_t> silent, went_silent;
  std::uint64_t n_states = 0, n_orders = 0, n_acks = 0, n_slots = 0, n_releases = 0, n_routes = 0;
  double first_t = 0.0, last_t = 0.0;
  while (!runtime::stop_requested()) {
    const double now = ticker.next();
    ep.rejoin_if_stalled(clock.now_s());
    for (const auto & s : ep->states.take()) {
      ++n_states;
      if (!monitor.update(s)) {
        continue;
      }
      if (seen.insert(s.vehicle_id).second && seen.size() == 1) {
        first_t = s.stamp_s;
      }
      last_t = std::max(last_t, s.stamp_s);
      last_heard[s.vehicle_id] = std::max(last_heard[s.vehicle_id], s.stamp_s);
      if (silent.erase(s.vehicle_id) != 0) {
        spdlog::info("t={:.2f} s: vehicle {} heard again", now, s.vehicle_id);
      }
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
    for (const auto & r : ep->routes.take()) {
      ++n_routes;
      nlohmann::json stretches = nlohmann::json::array();
      for (const auto & s : r.stretches) {
        stretches.push_back({{"crossroad", s.crossroad_id}, {"s_entry_m", s.s_entry_m},
                             {"s_exit_m", s.s_exit_m}, {"v_limit_mps", s.v_limit_mps}});
      }
      nlohmann::json profile = nlohmann::json::array();
      for (const auto & s : r.speed_profile) {
        profile.push_back({s.t_s, s.s_m, s.v_mps});
      }
      record(now, "route", {{"vehicle", r.vehicle_id}, {"route_seq", r.route_seq},
                            {"kind", r.kind == wire::VehicleKind::KIND_AGENT ? "agent" : "dynamic"},
                            {"nodes", r.nodes}, {"edges", r.edges}, {"stretches", stretches},
                            {"speed_profile", profile}, {"length_m", r.length_m},
                            {"v_max_mps", r.v_max_mps},
                            {"a_max_mps2", r.a_max_mps2},
                            {"vehicle_length_m", r.vehicle_length_m}});
    }
    for (const auto & o : ep->orders.take()) {
      ++n_orders;
      record(now, "order", {{"crossroad", o.crossroad_id}, {"owner", o.owner_id},
                            {"order_seq", o.order_seq}, {"stamp_s", o.stamp_s},
                            {"ack_deadline_s", o.ack_deadline_s}, {"vehicles", o.vehicles}});
    }
    for (const auto & a : ep->acks.take()) {
      ++n_acks;
      record(now, "ack", {{"vehicle", a.vehicle_id}, {"crossroad", a.crossroad_id},
                          {"owner", a.owner_id}, {"order_seq", a.order_seq},
                          {"stamp_s", a.stamp_s}, {"accepted", a.accepted}});
    }
    for (const auto & a : ep->slots.take()) {
      ++n_slots;
      nlohmann::json list = nlohmann::json::array();
      for (const auto & s : a.slots) {
        list.push_back({{"vehicle", s.vehicle_id}, {"rank", s.rank}, {"t_entry_s", s.t_entry_s},
                        {"t_exit_s", s.t_exit_s}, {"x1_m", s.x1_m}, {"x2_m", s.x2_m},
                        {"dynamic_obstacle", s.dynamic_obstacle}});
      }
      record(now, "slots", {{"crossroad", a.crossroad_id}, {"owner", a.owner_id},
                            {"order_seq", a.order_seq}, {"stamp_s", a.stamp_s}, {"slots", list}});
    }
    for (const auto & r : ep->releases.take()) {
      ++n_releases;
      record(now, "release", {{"vehicle", r.vehicle_id}, {"crossroad", r.crossroad_id},
                              {"owner", r.owner_id}, {"order_seq", r.order_seq},
                              {"stamp_s", r.stamp_s}});
    }
    for (const auto & h : ep->ownership.take()) {
      if (owners.insert(h.owner_id).second) {
        spdlog::info("owner {} announces {} crossroads", h.owner_id, h.crossroads.size());
      }
      record(now, "ownership", {{"owner", h.owner_id}, {"seq", h.seq}, {"stamp_s", h.stamp_s},
                                {"lease_s", h.lease_s}, {"crossroads", h.crossroads}});
    }
    for (const auto & [id, t] : last_heard) {
      if (!ended.count(id) && !silent.count(id) && now - t > kSilentAfterS) {
        silent.insert(id);
        went_silent.insert(id);
        spdlog::warn("t={:.2f} s: vehicle {} silent since t={:.2f} s (liveliness lost)", now, id, t);
      }
    }
    for (const auto & c : monitor.check(now)) {
      spdlog::error("COLLISION at t={:.2f} s: vehicle {} at ({:.1f}, {:.1f}) and vehicle {} at ({:.1f}, {:.1f})",
                    c.t_s, c.a, c.ax_m, c.ay_m, c.b, c.bx_m, c.by_m);
    }
    for (const auto & c : monitor.take_static_started()) {
      spdlog::error("COLLISION with static obstacle {} at t={:.2f} s: vehicle {} at ({:.1f}, {:.1f})",
                    c.obstacle, c.t_s, c.vehicle, c.x_m, c.y_m);
    }
  }
  nlohmann::json collisions = nlohmann::json::array();
  for (const auto & c : monitor.collisions()) {
    collisions.push_back({{"t_s", c.t_s}, {"a", c.a}, {"b", c.b}, {"a_xy", {c.ax_m, c.ay_m}},
                          {"b_xy", {c.bx_m, c.by_m}}, {"involves_agent", c.involves_agent}});
  }
  nlohmann::json static_collisions = nlohmann::json::array();
  for (const auto & c : monitor.static_collisions()) {
    static_collisions.push_back({{"t_s", c.t_s}, {"vehicle", c.vehicle}, {"obstacle", c.obstacle},
                                 {"xy", {c.x_m, c.y_m}}, {"agent", c.agent}});
  }
  nlohmann::json j = {{"vendor", mw::to_string(ep->participant->vendor())},
                      {"rejoins", ep.rejoins()},
                      {"vehicles_seen", seen.size()},
                      {"vehicle_ids_seen", seen},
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
                      {"vehicles_went_silent", went_silent},
                      {"vehicles_silent_at_end", silent},
                      {"collisions", monitor.collisions().size()},
                      {"collision_list", collisions},
                      {"static_obstacles", fleet.obstacles.size()},
                      {"static_collisions", monitor.static_collisions().size()},
                      {"static_collision_list", static_collisions}};
  runtime::write_output(cfg, "observer.json", j);
  runtime::write_traffic_stats(cfg, "observer", ep->participant->vendor(), ep.traffic());
  spdlog::info("stopping: {} vehicles seen, {} ended, {} collisions", seen.size(), ended.size(),
               monitor.collisions().size());
  return runtime::kExitOk;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"coopnav-observer: records a run from outside the cars. Checks footprint collisions "
               "on every broadcast state and writes observer.json, trace.jsonl (states) and "
               "protocol.jsonl (routes, orders, ACKs, slots, releases, ownership heartbeats) to "
               "run.out_dir; logs vehicles that fall silent before their end. "
               "Runs until SIGINT/SIGTERM.\nExit codes: 0 stopped cleanly, 2 bad configuration, "
               "3 runtime error."};
  return coopnav::runtime::run_process("coopnav-observer", app, argc, argv, run_observer);
}
