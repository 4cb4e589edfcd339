// coopnav-hostile-peer: a participant that joins a running fleet and sends what the protocol
// must refuse (docs/ARCHITECTURE.md "Safety rules"), all of it valid on the wire, so that it
// passes wire::is_valid and reaches the application: orders and slot tables from an owner id
// that owns nothing, an ownership heartbeat of that id claiming every crossroad, slot tables
// in the name of the real owners with impossible slots, replays of an old heartbeat, and
// states of a vehicle nobody knows, far away and absurdly fast. Until SIGINT/SIGTERM.
// Impersonating a real owner with plausible content is what DDS Security is for.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <thread>

#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/runtime/fleet.hpp"
#include "coopnav/runtime/locality.hpp"
#include "coopnav/runtime/process.hpp"

namespace
{
using namespace coopnav;

int run_hostile(const config::Config & cfg, std::uint32_t fake_owner, int crossroads, int vehicles,
                double period_s)
{
  auto participant =
    mw::make_participant(runtime::participant_config(cfg, "hostile-peer", runtime::Role::Tool, 0));
  // Orders, slot tables and states travel in tile partitions (docs/ARCHITECTURE.md): the peer
  // writes into every tile of the city, so that every vehicle and owner hears it.
  const runtime::Fleet fleet = runtime::load_fleet(cfg);
  const auto loc = runtime::load_locality(cfg, *fleet.city);
  const mw::EndpointOptions everywhere{
    loc ? runtime::partitions_of(loc, locality::road_tiles(*fleet.city, loc->tiling, 0.0))
        : std::vector<std::string>{}};
  mw::Publisher<wire::CoordinationOrder> orders(*participant, everywhere);
  mw::Publisher<wire::SlotAssignment> slots(*participant, everywhere);
  mw::Publisher<wire::CrossroadOwnership> ownership(*participant);
  mw::Publisher<wire::VehicleState> states(*participant, everywhere);
  const core::SimClock clock = runtime::make_clock(cfg);
  const int real_owners = static_cast<int>(cfg.get_int("fleet.infrastructure"));
  std::uint64_t round = 0;
  while (!runtime::stop_requested()) {
    const double now = clock.now_s();
    ++round;
    wire::CrossroadOwnership claim;
    claim.owner_id = fake_owner;
    claim.seq = round;
    claim.stamp_s = now;
    claim.lease_s = 3600.0;
    for (int c = 0; c < crossroads; ++c) {
      claim.crossroads.push_back(static_cast<std::uint32_t>(c));
    }
    ownership.publish(claim);
    // A replay of owner 0's first heartbeat, claiming everything.
    wire::CrossroadOwnership replay = claim;
    replay.owner_id = 0;
    replay.seq = 1;
    ownership.publish(replay);
    for (int c = 0; c < crossroads; ++c) {
      wire::CoordinationOrder o;
      o.crossroad_id = static_cast<std::uint32_t>(c);
      o.owner_id = fake_owner;
      o.order_seq = round;
      o.stamp_s = now;
      o.ack_deadline_s = now + 0.5;
      wire::SlotAssignment go;  // "everybody may go now"
      go.crossroad_id = o.crossroad_id;
      go.owner_id = fake_owner;
      go.order_seq = round;
      go.stamp_s = now;
      wire::SlotAssignment impossible = go;  // in the real owner's name, exit before entry
      impossible.owner_id = static_cast<std::uint32_t>(c % real_owners);
      impossible.stamp_s = now + 0.01;
      for (int v = 0; v < std::min(vehicles, 32); ++v) {
        o.vehicles.push_back(static_cast<std::uint32_t>(v));
        wire::Slot s;
        s.vehicle_id = static_cast<std::uint32_t>(v);
        s.rank = static_cast<std::uint32_t>(v);
        s.t_entry_s = now;
        s.t_exit_s = now + 30.0;
        go.slots.push_back(s);
        s.t_exit_s = now - 5.0;
        impossible.slots.push_back(s);
      }
      orders.publish(o);
      slots.publish(go);
      slots.publish(impossible);
    }
    wire::VehicleState ghost;
    ghost.vehicle_id = 900;
    ghost.seq = round;
    ghost.stamp_s = now;
    ghost.x_m = 1e7;
    ghost.y_m = -1e7;
    ghost.v_mps = 1e6;
    ghost.length_m = 4.0;
    ghost.width_m = 1.8;
    states.publish(ghost);
    runtime::sleep_until(std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(period_s)));
  }
  spdlog::info("sent {} hostile rounds", round);
  return runtime::kExitOk;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"coopnav-hostile-peer: joins a fleet's domain and sends what the protocol must "
               "refuse (foreign owner's orders, slots and heartbeats, impossible slots in the "
               "real owners' names, replayed heartbeats, absurd states), until SIGINT/SIGTERM."};
  std::uint32_t fake_owner = 77;
  int crossroads = 64;
  int vehicles = 32;
  double period_s = 0.2;
  app.add_option("--fake-owner", fake_owner, "owner id it pretends to be (owns nothing)");
  app.add_option("--crossroads", crossroads, "crossroad ids 0..N-1 it targets")->check(CLI::Range(1, 10000));
  app.add_option("--vehicles", vehicles, "vehicle ids 0..N-1 it targets (at most 32 per message)")
    ->check(CLI::Range(1, 1000));
  app.add_option("--period", period_s, "seconds between rounds")->check(CLI::Range(0.01, 60.0));
  return runtime::run_process("hostile-peer", app, argc, argv, [&](const config::Config & cfg) {
    return run_hostile(cfg, fake_owner, crossroads, vehicles, period_s);
  });
}
