// coopnav-infrastructure: owner of a share of the crossroads (crossroad id % K == index), or a
// standby (index >= K) that takes over the crossroads of an owner that fell silent.
// Wires coopnav::infrastructure::CrossroadOwner to the middleware; all logic is there.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <nlohmann/json.hpp>

#include "coopnav/infrastructure/crossroad_owner.hpp"
#include "coopnav/middleware/partitioned.hpp"
#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/runtime/fleet.hpp"
#include "coopnav/runtime/locality.hpp"
#include "coopnav/runtime/process.hpp"
#include "coopnav/runtime/rejoining.hpp"
#include "coopnav/traffic/ownership_table.hpp"

namespace
{

using namespace coopnav;

constexpr double kRejoinDiscoveryS = 5.0;  // sim s

/// Every DDS entity of the owner process, made anew (participant included) when it rejoins
/// after standing still (runtime::Rejoining says why).
struct Endpoints
{
  Endpoints(mw::ParticipantPtr p, const mw::EndpointOptions & heard, std::shared_ptr<mw::Wakeup> ack_arrived)
  : participant(std::move(p)), order_pub(*participant), slot_pub(*participant),
    ownership_pub(*participant), states(*participant, heard), routes(*participant, heard),
    acks(*participant, mw::EndpointOptions{{}, std::move(ack_arrived)}), releases(*participant),
    ownership(*participant)
  {
  }

  mw::ParticipantPtr participant;
  // Orders and slot tables go into the tile of their crossroad (runtime::crossroad_partition):
  // only the cars whose itinerary passes a crossroad of that tile read them and ACKNACK them.
  mw::PartitionedPublisher<wire::CoordinationOrder> order_pub;
  mw::PartitionedPublisher<wire::SlotAssignment> slot_pub;
  mw::Publisher<wire::CrossroadOwnership> ownership_pub;
  mw::Subscription<wire::VehicleState> states;
  mw::Subscription<wire::RouteAnnouncement> routes;
  // An ACK wakes the loop, which notes when it came (the round trip), not at the next tick.
  mw::Subscription<wire::CoordinationAck> acks;
  mw::Subscription<wire::Release> releases;
  // Every owner hears the others: a standby to take over silent owners' crossroads, all of
  // them to give up a crossroad that a higher id holds too.
  mw::Subscription<wire::CrossroadOwnership> ownership;
};

/// Wall seconds spent on one kind of work of the main loop: how often, in all, the longest.
struct WallSpent
{
  int count = 0;
  double total_s = 0.0;
  double max_s = 0.0;

  void add(double s)
  {
    ++count;
    total_s += s;
    max_s = std::max(max_s, s);
  }
  nlohmann::json json() const { return {{"count", count}, {"total_s", total_s}, {"max_s", max_s}}; }
};

double wall_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The tiles whose order and slot writers are yet to be made, made a few per loop pass.
/// While the vehicles' discovery runs, making the two writers of a tile took up to 7 s of wall
/// time at N = 100 on two cores (waiting on a lock of a Fast DDS thread starved of CPU), and
/// the routes heard name about a hundred tiles. Made in the pass that heard them, the loop
/// stood still past the peers' participant lease: it rejoined, heard every route again
/// (routes are latched), made every writer again, and stood still again (docs/PERFORMANCE.md,
/// session 30).
class DueWriters
{
public:
  void add(const std::string & partition)
  {
    if (queued_.insert(partition).second) {
      due_.push_back(partition);
    }
  }
  /// The tile due first, out of the queue.
  std::string pop()
  {
    std::string p = std::move(due_.front());
    due_.pop_front();
    queued_.erase(p);
    return p;
  }
  bool empty() const { return due_.empty(); }
  std::size_t size() const { return due_.size(); }

private:
  std::deque<std::string> due_;
  std::set<std::string> queued_;
};

/// Wall time a loop pass may spend making writers (a control period is 50 ms).
constexpr double kWriterBudgetS = 0.02;
/// A loop pass longer than this (wall) is logged with what it spent its time on.
constexpr double kSlowPassS = 1.0;

double percentile(std::vector<double> v, double q)
{
  if (v.empty()) {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

int run_infrastructure(const config::Config & cfg)
{
  const auto index = static_cast<std::uint32_t>(cfg.get_int("infrastructure.id"));
  const int owners = static_cast<int>(cfg.get_int("fleet.infrastructure"));
  const int standbys = static_cast<int>(cfg.get_int("fleet.standby_owners"));
  const std::uint32_t owner_ids = runtime::owner_id_count(cfg);
  if (index >= owner_ids) {
    throw config::ConfigError("infrastructure.id: " + std::to_string(index) +
                              " is not below fleet.infrastructure + fleet.standby_owners (" +
                              std::to_string(owner_ids) + ")");
  }
  const bool standby = static_cast<int>(index) >= owners;
  const std::string name = "infrastructure-" + std::to_string(index);
  runtime::Fleet fleet = runtime::load_fleet(cfg);
  const std::optional<runtime::Locality> loc = runtime::load_locality(cfg, *fleet.city);
  const auto crossroads =
    standby ? std::vector<std::uint32_t>{} : scenario::owned_crossroads(*fleet.city, index, owners);
  // A standby hears (and may come to own) every crossroad: the one share of a single owner.
  const std::vector<std::uint32_t> watched =
    standby ? scenario::owned_crossroads(*fleet.city, 0, 1) : crossroads;

  infrastructure::OwnerParams params;
  params.approach_distance_m = cfg.get_double("infrastructure.approach_distance_m");
  params.order_horizon_s = cfg.get_double("infrastructure.order_horizon_s");
  params.ack_timeout_s = cfg.get_double("infrastructure.ack_timeout_s");
  params.republish_s = cfg.get_double("infrastructure.republish_s");
  params.default_a_max_mps2 = cfg.get_double("vehicle.a_max_mps2");
  params.priority.gap_s = cfg.get_double("infrastructure.gap_s");
  params.priority.gamma1 = cfg.get_double("infrastructure.gamma1");
  params.priority.gamma2 = cfg.get_double("infrastructure.gamma2");
  params.joint_gap_m = scenario::kJointOwnershipLaneM;
  infrastructure::CrossroadOwner owner(index, crossroads, params);

  const auto participant_config =
    runtime::participant_config(cfg, name, runtime::Role::Infrastructure, static_cast<int>(index));
  auto participant = mw::make_participant(participant_config);
  if (standby) {
    spdlog::info("standby owner {} of {}: watches all {} crossroads, vendor {}", index,
                 cfg.get_string("map"), watched.size(), mw::to_string(participant->vendor()));
  } else {
    spdlog::info("owner {} of {}: {} of {} crossroads, vendor {}", index, cfg.get_string("map"),
                 crossroads.size(), fleet.city->tg().num_crossroads(), mw::to_string(participant->vendor()));
  }

  // It hears the tiles within locality.hearing_m of its crossroads (docs/ARCHITECTURE.md).
  std::set<locality::Tile> near_mine;
  for (const auto id : watched) {
    if (loc) {
      for (const auto & t : loc->tiling.tiles_near(fleet.city->tg().node(id).position, loc->hearing_m)) {
        near_mine.insert(t);
      }
    }
  }
  const mw::EndpointOptions heard{runtime::partitions_of(loc, near_mine)};
  if (loc) {
    spdlog::info("locality: reads {} tiles of {} m around its crossroads", near_mine.size(),
                 loc->tiling.tile_m());
  }
  const auto ack_arrived = std::make_shared<mw::Wakeup>();
  runtime::Rejoining<Endpoints> ep(participant_config, std::move(participant), [&](mw::ParticipantPtr p) {
    return std::make_unique<Endpoints>(std::move(p), heard, ack_arrived);
  });
  const auto coordination_partition = [&](std::uint32_t crossroad) {
    return runtime::crossroad_partition(loc, *fleet.city, crossroad);
  };
  // A tile's writers are made well before a car there is close enough for an order, so that
  // they have matched its readers by then (samples of a reliable volatile writer sent before
  // the match never reach it): an owner's before its loop, the others' once a route through
  // one of their crossroads there is heard (prepare_writers), a few per pass (DueWriters).
  const auto make_writers = [&](const std::string & partition) {
    ep->order_pub.prepare(partition);
    ep->slot_pub.prepare(partition);
  };
  DueWriters due_writers;
  const auto prepare_writers = [&](std::uint32_t crossroad) {
    const std::string partition = coordination_partition(crossroad);
    if (!ep->order_pub.has(partition) || !ep->slot_pub.has(partition)) {
      due_writers.add(partition);
    }
  };
  WallSpent writers_spent;  // making the writers of a tile ahead of its orders
  {
    // Now, while few vehicles have joined, a writer is made in milliseconds (DueWriters says
    // what it took in the loop). A standby's and a rejoined owner's come with the routes.
    std::set<std::string> own_tiles;
    for (const auto id : crossroads) {
      own_tiles.insert(coordination_partition(id));
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto & partition : own_tiles) {
      make_writers(partition);
    }
    spdlog::info("made the order and slot writers of the {} tiles of our crossroads in {:.2f} s (wall)",
                 own_tiles.size(), wall_since(t0));
  }
  WallSpent step_spent;     // the owner's decisions (CrossroadOwner::step)
  WallSpent publish_spent;  // writing the orders, slot tables and heartbeats of a pass
  WallSpent pass_spent;     // passes longer than kSlowPassS

  const core::SimClock clock = runtime::make_clock(cfg);
  // Between the vehicles' ticks: at N = 100 an owner that woke with the 100 vehicles waited
  // for the CPU behind them, and its heartbeats and orders came late (docs/PERFORMANCE.md).
  runtime::SimTicker ticker(clock, cfg.get_double("vehicle.control_rate_hz"),
                            cfg.get_double("infrastructure.tick_phase"));
  const double heartbeat_period = 1.0 / cfg.get_double("infrastructure.heartbeat_hz");
  double next_heartbeat = -1e300;
  const double lease_s = 4.0 * heartbeat_period * clock.time_scale();
  traffic::OwnershipTable table(owner_ids);
  std::set<std::uint32_t> foreign_owners;  // warned of once each
  int heartbeats_rejected = 0;
  std::map<std::uint32_t, double> ownerless_since;
  int taken_over = 0;  // crossroads adopted
  int given_up = 0;
  // Standby j waits (1 + j) takeover_s; an owner taking back its own share waits for every
  // standby first, so that it does not contend with one.
  const double takeover_s = cfg.get_double("infrastructure.takeover_s");
  const double takeover_after_s = standby ? (1.0 + static_cast<double>(static_cast<int>(index) - owners)) * takeover_s
                                          : (1.0 + static_cast<double>(standbys)) * takeover_s;
  // Nothing is taken over before every owner could have been heard: two leases from the
  // start; after a rejoin, also the new participant's discovery (0.3 to 3 s measured, 12 cars).
  double joined_s = clock.now_s();
  double hear_all_after_s = 2.0 * lease_s;
  while (!runtime::stop_requested()) {
    const auto tick = ticker.next_or(*ack_arrived);
    if (!tick) {
      // Between ticks, stamped when it came: the round trip is no longer rounded up to the
      // tick. The decision waits for the tick (step), which sees every crossroad.
      for (const auto & a : ep->acks.take()) {
        owner.on_ack(a, clock.now_s());
      }
      continue;
    }
    const double now = *tick;
    const auto pass_start = std::chrono::steady_clock::now();
    if (const auto stood_wall_s = ep.rejoin_if_stalled(now)) {
      joined_s = clock.now_s();  // `now` is the tick due before the stall
      hear_all_after_s = 2.0 * lease_s + kRejoinDiscoveryS;
      next_heartbeat = now;  // announce at once what we own
      const double stood_s = *stood_wall_s * clock.time_scale();
      if (stood_s > lease_s && !owner.crossroads().empty()) {
        // Our claims lapsed at every reader while we stood still, and a standby may have taken
        // the crossroads over; what we knew of them (orders, slots) is stale. They are taken
        // back the way a standby takes them, once nobody has owned them for takeover_after_s.
        const auto lapsed = owner.crossroads();
        for (const auto id : lapsed) {
          owner.give_up(id);
        }
        given_up += static_cast<int>(lapsed.size());
        spdlog::warn("t={:.2f} s: stood still {:.2f} s (sim), past our lease of {:.2f} s: gave up "
                     "our {} crossroads (taken back once ownerless for {:.2f} s)", now,
                     stood_s, lease_s, lapsed.size(), takeover_after_s);
      }
    }
    for (const auto & h : ep->ownership.take()) {
      if (h.owner_id != index && table.update(h) == traffic::OwnershipTable::Heard::Foreign) {
        ++heartbeats_rejected;
        if (foreign_owners.insert(h.owner_id).second) {
          spdlog::warn("t={:.2f} s: ownership heartbeats from id {}, which is no configured owner "
                       "(0 .. {}): ignored", now, h.owner_id, owner_ids - 1);
        }
      }
    }
    // Two owners claiming one crossroad (one missed the other's heartbeats): it is the higher
    // id's, for the vehicles too (traffic::OwnershipTable).
    for (const auto id : std::vector<std::uint32_t>(owner.crossroads().begin(), owner.crossroads().end())) {
      if (const auto other = table.owner_of(id, now); other && *other > index) {
        owner.give_up(id);
        ++given_up;
        spdlog::warn("t={:.2f} s: crossroad {} is claimed by owner {} too (the higher id holds it): "
                     "given up", now, id, *other);
      }
    }
    // Takes over what has had no owner for takeover_after_s.
    for (const auto id : watched) {
      if (owner.owns(id) || table.owner_of(id, now)) {
        ownerless_since.erase(id);
        continue;
      }
      const double since = ownerless_since.try_emplace(id, now).first->second;
      if (now - since >= takeover_after_s && now - joined_s >= hear_all_after_s) {
        owner.adopt(id);
        prepare_writers(id);
        ++taken_over;
        ownerless_since.erase(id);
        spdlog::warn("t={:.2f} s: crossroad {} had no owner for {:.2f} s: taken over", now, id, now - since);
        next_heartbeat = now;  // announce it at once
      }
    }
    for (const auto & r : ep->routes.take()) {
      for (const auto & stretch : r.stretches) {
        if (owner.owns(stretch.crossroad_id)) {
          prepare_writers(stretch.crossroad_id);
        }
      }
      owner.on_route(r);
    }
    for (const auto & s : ep->states.take()) {
      owner.on_state(s, now);
    }
    for (const auto & a : ep->acks.take()) {
      owner.on_ack(a, now);
    }
    for (const auto & r : ep->releases.take()) {
      owner.on_release(r);
    }
    int writers_made = 0;
    double writers_s = 0.0;
    // At least one tile a pass, so that the queue drains however slow a writer is to make.
    while (!due_writers.empty() && (writers_made == 0 || wall_since(pass_start) < kWriterBudgetS)) {
      const std::string partition = due_writers.pop();
      const auto t0 = std::chrono::steady_clock::now();
      make_writers(partition);
      const double s = wall_since(t0);
      writers_spent.add(s);
      writers_s += s;
      ++writers_made;
    }
    const auto step_start = std::chrono::steady_clock::now();
    const auto out = owner.step(now);
    const double step_s = wall_since(step_start);
    step_spent.add(step_s);
    for (const auto & c : owner.take_contacts()) {
      if (c.regained_s < 0.0) {
        // The reader's match counts tell a writer that went away (discovery, liveliness) from
        // samples that stopped coming.
        const auto st = ep->states.status();
        spdlog::warn("t={:.2f} s: vehicle {} unheard since t={:.2f} s at s={:.1f} m, {:.1f} m before "
                     "crossroad {} (no order without its states; state reader: {} writers matched, "
                     "{} alive)", now, c.vehicle_id, c.last_heard_s, c.s_m, c.entry_s_m - c.s_m,
                     c.crossroad_id, st.matched_writers, st.alive_writers);
      } else {
        spdlog::info("t={:.2f} s: vehicle {} heard again after {:.2f} s, at s={:.1f} m", now,
                     c.vehicle_id, c.regained_s - c.last_heard_s, c.s_m);
      }
    }
    const auto publish_start = std::chrono::steady_clock::now();
    for (const auto & o : out.orders) {
      ep->order_pub.publish(o, coordination_partition(o.crossroad_id));
      spdlog::debug("crossroad {}: order {} to {} vehicles", o.crossroad_id, o.order_seq, o.vehicles.size());
    }
    for (const auto & a : out.slots) {
      ep->slot_pub.publish(a, coordination_partition(a.crossroad_id));
    }
    if (now >= next_heartbeat) {
      ep->ownership_pub.publish(owner.heartbeat(now, lease_s));
      next_heartbeat = now + heartbeat_period * clock.time_scale();
    }
    const double publish_s = wall_since(publish_start);
    publish_spent.add(publish_s);
    if (const double pass_s = wall_since(pass_start); pass_s > kSlowPassS) {
      pass_spent.add(pass_s);
      spdlog::warn("t={:.2f} s: a loop pass took {:.2f} s (wall): {:.2f} s making the writers of {} "
                   "tiles ({} still due), {:.2f} s deciding, {:.2f} s publishing {} orders and {} "
                   "slot tables", now, pass_s, writers_s, writers_made, due_writers.size(), step_s,
                   publish_s, out.orders.size(), out.slots.size());
    }
  }
  const auto & c = owner.counters();
  spdlog::info("stopping: {} orders, {} ACKs, {} ACK timeouts, {} slots, {} releases, {} expired, "
               "{} revoked, {} rejected, {} decisions ({} orders evaluated)",
               c.orders, c.acks, c.ack_timeouts, c.slots, c.releases, c.expired, c.revoked, c.rejected,
               c.decisions, c.orders_evaluated);
  nlohmann::json j = {{"owner_id", index},
                      {"vendor", mw::to_string(ep->participant->vendor())},
                      {"rejoins", ep.rejoins()},
                      {"standby", standby},
                      {"crossroads", owner.crossroads().size()},
                      {"taken_over", taken_over},
                      {"given_up", given_up},
                      {"heartbeats_rejected", heartbeats_rejected},
                      {"orders", c.orders},
                      {"acks", c.acks},
                      {"ack_timeouts", c.ack_timeouts},
                      {"rejected", c.rejected},
                      {"late_acks", c.late_acks},
                      {"decisions", c.decisions},
                      {"conflicts", c.conflicts},
                      {"orders_evaluated", c.orders_evaluated},
                      {"slots", c.slots},
                      {"releases", c.releases},
                      {"expired", c.expired},
                      {"revoked", c.revoked},
                      {"round_trip_s_median", percentile(c.round_trips_s, 0.5)},
                      {"round_trip_s_p99", percentile(c.round_trips_s, 0.99)},
                      {"round_trips", c.round_trips_s.size()},
                      {"round_trips_s_each", c.round_trips_s},
                      {"round_trip_last_ack_from", c.round_trip_last_ack_from},
                      {"contacts_lost", c.contacts_lost},
                      {"control_ticks_missed", ticker.missed()},
                      {"control_ticks_missed_before_start", ticker.missed_before_start()},
                      {"wall_making_writers", writers_spent.json()},
                      {"wall_deciding", step_spent.json()},
                      {"wall_publishing", publish_spent.json()},
                      {"wall_slow_passes", pass_spent.json()}};
  runtime::write_output(cfg, "infrastructure/" + name + ".json", j);
  runtime::write_traffic_stats(cfg, name, ep->participant->vendor(), ep.traffic());
  return runtime::kExitOk;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"coopnav-infrastructure: owns the crossroads whose id % fleet.infrastructure equals "
               "infrastructure.id; sends coordination orders to approaching agents, collects ACKs, "
               "chooses the crossing order and publishes the slots. With infrastructure.id at or "
               "above fleet.infrastructure it is a standby that takes over crossroads whose owner "
               "fell silent. Runs until SIGINT/SIGTERM.\n"
               "Exit codes: 0 stopped cleanly, 2 bad configuration, 3 runtime error."};
  return coopnav::runtime::run_process("coopnav-infrastructure", app, argc, argv, run_infrastructure);
}
