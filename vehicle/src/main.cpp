// coopnav-vehicle: one car of the fleet (agent or dynamic obstacle), one OS process.
// Wires the onboard stack (coopnav::vehicle::Onboard) to the middleware; all logic is there.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "coopnav/middleware/partitioned.hpp"
#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/runtime/fleet.hpp"
#include "coopnav/runtime/locality.hpp"
#include "coopnav/runtime/planning_params.hpp"
#include "coopnav/runtime/process.hpp"
#include "coopnav/runtime/rejoining.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/vehicle/discovery_gate.hpp"
#include "coopnav/vehicle/onboard.hpp"

namespace
{
using namespace coopnav;

// The longest control step: a later tick than this takes the car on in control periods.
constexpr double kMaxStepS = 0.2;
// A stall longer than this is not caught up beyond it (the car's picture is forgotten by then).
constexpr double kMaxCatchUpS = 30.0;
// A car its crossroad's owner has not listed as heard for this long (sim s; heartbeats come
// at 2 Hz) makes its state and route writers anew; still unheard as long again, it rejoins.
constexpr double kRenewUnheardAfterS = 5.0;
/// At most this often (sim s) a car makes its ownership reader anew, then rejoins, while no
/// owner holds the crossroad ahead as far as it knows: matching a new reader takes seconds on
/// a loaded machine, discovering the domain anew longer.
constexpr double kRenewOwnershipReaderAfterS = 20.0;
/// A repair that did not help is repeated after twice the wait of the one before, up to this
/// (sim s): each one after the first rejoins, and a new participant discovers the domain anew,
/// which under Cyclone DDS at N = 100 took longer than 20 s (76 s for 100 idle participants
/// with Cyclone's default heartbeats, 17 s with deploy/dds/cyclonedds.xml's; docs/PERFORMANCE.md,
/// session 35). Rejoining every 20 s, 56 of 100 Cyclone cars rejoined 687 times in 260 s and
/// never heard an owner, and discovering their new participants kept both cores busy.
constexpr double kLongestRepairWaitS = 160.0;
/// The wait before the next repair of a streak of `done` repairs, the first `first_s` after the
/// first one.
double repair_wait_s(double first_s, int done)
{
  return done <= 1 ? first_s : std::min(kLongestRepairWaitS, first_s * std::exp2(done - 1));
}
/// A car refused entry at a stop line this long (sim s) logs why, at most once per period.
constexpr double kLongRefusalS = 10.0;
constexpr double kRefusalLogPeriodS = 15.0;

/// What the car's ownership table holds for a crossroad: "no heartbeat named it yet", "the
/// last claim, owner 0's, lapsed 2.10 s ago (...)" or "owner 1 holds it (...)".
std::string describe_claim(const std::optional<traffic::OwnershipTable::Claim> & claim, double now)
{
  if (!claim) {
    return "no heartbeat named it yet";
  }
  if (claim->expires_s < now) {
    return fmt::format("the last claim, owner {}'s, lapsed {:.2f} s ago (heartbeat stamped t={:.2f} s)",
                       claim->owner, now - claim->expires_s, claim->stamp_s);
  }
  return fmt::format("owner {} holds it (heartbeat stamped t={:.2f} s)", claim->owner, claim->stamp_s);
}

/// What a car waiting for a slot knows of the crossroad's owner: the claim, and whether the
/// owner's heartbeats list the car as heard (a car never ordered tells an owner that does not
/// hear it from one that hears it and still sends no order).
std::string owner_view(const vehicle::Onboard & onboard, std::uint32_t crossroad, double now)
{
  const auto & table = onboard.ownership();
  std::string view = describe_claim(table.claim_on(crossroad), now);
  if (const auto owner = table.owner_of(crossroad, now)) {
    const auto heard = table.hears(*owner, onboard.id());
    view += !heard ? "; it lists nobody as heard" : *heard ? "; it lists us as heard" : "; it does not list us as heard";
  }
  return view;
}

/// One line for the log: "crossroad 338 (decided with 337): its slot opens at t=40.60 s, ...".
std::string describe(const vehicle::Onboard::EntryRefusal & r)
{
  using Why = vehicle::Onboard::EntryRefusal::Why;
  const std::string where = r.crossroad_id == r.stop_line_of
                              ? fmt::format("crossroad {}", r.crossroad_id)
                              : fmt::format("crossroad {} (decided with {})", r.crossroad_id, r.stop_line_of);
  switch (r.why) {
    case Why::HeldAtLaneExit: return where + ": a lane exit guard holds at its stop line";
    case Why::BoxBlocked: return where + ": the car ahead stands less than a car length past its exit";
    case Why::NoSlot: return where + ": no slot";
    case Why::OwnerLapsed: return where + ": the slot's owner does not hold the crossroad as far as we know";
    case Why::TooEarly:
      return where + fmt::format(": its slot opens at t={:.2f} s, and our front could be there at t={:.2f} s", r.b_s, r.a_s);
    case Why::TooLate:
      return where + fmt::format(": its slot was to be entered by t={:.2f} s", r.b_s);
    case Why::CannotClear:
      return where + fmt::format(": its slot ends at t={:.2f} s, and we would be out at t={:.2f} s at the earliest", r.b_s, r.a_s);
    case Why::GivesWay: return where + fmt::format(": gives way to vehicle {}", r.other);
  }
  return where;
}

/// Every DDS entity of the vehicle process, made anew (participant included) when it rejoins
/// (runtime::Rejoining says why). In a vehicle that stood still, new endpoints on the old
/// participant brought back some peers, not all; without the rejoin, the car behind once
/// drove into the stalled car when its 30 s memory of the silent car ran out.
struct Endpoints
{
  Endpoints(mw::ParticipantPtr p, const mw::EndpointOptions & on_itinerary,
            const std::vector<std::string> & heard, const std::vector<std::string> & coordinated,
            std::shared_ptr<mw::Wakeup> order_arrived)
  : participant(std::move(p)), state_pub(*participant), ack_pub(*participant),
    release_pub(*participant), platoon_msgs(*participant, heard), states(*participant, heard),
    routes(*participant, heard),
    orders(*participant, coordinated, mw::MovingSubscription<wire::CoordinationOrder>::kHandover,
           std::move(order_arrived)),
    slots(*participant, coordinated)
  {
    ownership.emplace(*participant);
    route_pub.emplace(*participant, on_itinerary);
    platoon_pub.emplace(*participant, on_itinerary);
  }

  mw::ParticipantPtr participant;
  mw::PartitionedPublisher<wire::VehicleState> state_pub;
  // Route and platoon writers are made anew for the tiles of a new route (optional for that).
  std::optional<mw::Publisher<wire::RouteAnnouncement>> route_pub;
  mw::Publisher<wire::CoordinationAck> ack_pub;
  mw::Publisher<wire::Release> release_pub;
  std::optional<mw::Publisher<wire::PlatoonMessage>> platoon_pub;
  mw::MovingSubscription<wire::PlatoonMessage> platoon_msgs;
  mw::MovingSubscription<wire::VehicleState> states;
  mw::MovingSubscription<wire::RouteAnnouncement> routes;
  // Orders and slot tables travel in the tiles of their crossroads; the car reads those of the
  // crossroads on its itinerary (anew when it replans). An order wakes the loop: it is
  // answered at once, not at the next tick.
  mw::MovingSubscription<wire::CoordinationOrder> orders;
  mw::MovingSubscription<wire::SlotAssignment> slots;
  // Made anew when no owner holds the crossroad the car is about to reach as far as it knows
  // (optional for that).
  std::optional<mw::Subscription<wire::CrossroadOwnership>> ownership;
};

/// Logs orders refused because their sender did not own the crossroad as far as the car
/// knew, with why. At most one line per crossroad every kEveryS of sim time: an owner that
/// thinks it owns a crossroad repeats its order every round.
class RefusalLog
{
public:
  void add(const vehicle::Onboard::RefusedOrder & r)
  {
    auto & [logged_s, since] = crossroads_.try_emplace(r.crossroad, -1e300, 0).first->second;
    ++since;
    if (r.t_s - logged_s < kEveryS) {
      return;
    }
    const std::string why = describe_claim(r.claim, r.t_s);
    spdlog::warn("t={:.2f} s: refused order {} of owner {} for crossroad {}: {} ({} refused "
                 "there since the last such line)", r.t_s, r.order_seq, r.owner, r.crossroad, why,
                 since);
    logged_s = r.t_s;
    since = 0;
  }

private:
  static constexpr double kEveryS = 5.0;
  std::map<std::uint32_t, std::pair<double, int>> crossroads_;  // last line's time, refusals since
};

vehicle::SensorLayerParams sensor_layer_params(const config::Config & cfg)
{
  vehicle::SensorLayerParams p;
  p.sensor.range_m = cfg.get_double("sensor.range_m");
  p.sensor.rays = static_cast<int>(cfg.get_int("sensor.rays"));
  p.sensor.fov_rad = cfg.get_double("sensor.fov_rad");
  p.sensor.noise_sd_m = cfg.get_double("sensor.noise_sd_m");
  p.sensor.rate_hz = cfg.get_double("sensor.rate_hz");
  p.grid.resolution_m = cfg.get_double("occupancy.resolution_m");
  p.grid.shadow_depth_m = cfg.get_double("occupancy.shadow_depth_m");
  p.grid.clear_range_m = cfg.get_double("occupancy.clear_range_m");
  p.keep_radius_m = cfg.get_double("occupancy.keep_radius_m");
  p.escape.planner = cfg.get_string("escape.planner") == "sst" ? escape::PlannerType::kSst
                                                                 : escape::PlannerType::kRrt;
  p.escape.solve_time_s = cfg.get_double("escape.solve_time_s");
  p.escape.goal_heading_tolerance_rad = cfg.get_double("escape.goal_heading_tolerance_rad");
  p.escape.goal_position_tolerance_m = cfg.get_double("escape.goal_position_tolerance_m");
  p.escape.goal_speed_tolerance_mps = cfg.get_double("escape.goal_speed_tolerance_mps");
  p.goal_stretch_m = cfg.get_double("escape.goal_stretch_m");
  p.goal_clear_m = cfg.get_double("escape.goal_clear_m");
  p.body_margin_m = cfg.get_double("escape.body_margin_m");
  p.abort_margin_m = cfg.get_double("escape.abort_margin_m");
  p.dodge_range_m = cfg.get_double("escape.dodge_range_m");
  p.standoff_m = cfg.get_double("escape.standoff_m");
  p.left_m = cfg.get_double("escape.left_m");
  p.right_m = cfg.get_double("escape.right_m");
  p.retry_s = cfg.get_double("escape.retry_s");
  p.oncoming_clear_m = cfg.get_double("escape.oncoming_clear_m");
  // A car waiting at its standoff must be close enough to plan, or it waits for ever.
  if (p.standoff_m >= p.dodge_range_m) {
    throw config::ConfigError("escape.standoff_m: " + std::to_string(p.standoff_m) +
                              " must be below escape.dodge_range_m (" +
                              std::to_string(p.dodge_range_m) + ")");
  }
  return p;
}

vehicle::DiscoveryGateParams discovery_gate_params(const config::Config & cfg)
{
  vehicle::DiscoveryGateParams p;
  p.min_s = cfg.get_double("vehicle.discovery_settle_s");
  p.quiet_s = cfg.get_double("vehicle.discovery_quiet_s");
  p.max_s = cfg.get_double("vehicle.discovery_max_s");
  if (p.max_s < p.min_s) {
    throw config::ConfigError("vehicle.discovery_max_s: " + std::to_string(p.max_s) +
                              " is below vehicle.discovery_settle_s (" + std::to_string(p.min_s) + ")");
  }
  return p;
}

int run_vehicle(const config::Config & cfg)
{
  const auto id = static_cast<std::uint32_t>(cfg.get_int("vehicle.id"));
  runtime::Fleet fleet = runtime::load_fleet(cfg);
  const std::optional<runtime::Locality> loc = runtime::load_locality(cfg, *fleet.city);
  if (id >= fleet.trips.size()) {
    throw config::ConfigError("vehicle.id: " + std::to_string(id) + " is not below fleet.vehicles (" +
                              std::to_string(fleet.trips.size()) + ")");
  }
  const scenario::Trip & trip = fleet.trips[id];
  vehicle::DiscoveryGate discovery(discovery_gate_params(cfg));
  const std::string name = "vehicle-" + std::to_string(id);

  const kinematics::CarParams car = runtime::car_params(cfg);
  vehicle::OnboardParams params;
  params.owners = runtime::owner_id_count(cfg);
  params.length_m = car.length_m;
  params.width_m = car.width_m;
  params.rear_axle_offset_m = car.rear_axle_offset_m;
  params.a_max_mps2 = car.a_max_mps2;
  params.min_gap_m = cfg.get_double("vehicle.min_gap_m");
  params.headway_s = cfg.get_double("vehicle.headway_s");
  params.lateral_accel_mps2 = cfg.get_double("vehicle.lateral_accel_mps2");
  params.entry_slack_s = cfg.get_double("vehicle.entry_slack_s");
  params.replan_period_s = cfg.get_double("vehicle.replan_period_s");
  vehicle::Onboard onboard(*fleet.city, trip, params, car, runtime::tiji_params(cfg));
  std::vector<std::uint32_t> before_me;
  for (const auto & other : fleet.trips) {
    if (other.vehicle_id < id && other.start_edge == trip.start_edge) {
      before_me.push_back(other.vehicle_id);
    }
  }
  onboard.set_spawn_predecessors(before_me);
  if (!fleet.obstacles.empty()) {
    std::vector<sensing::Shape> world;
    for (const auto & o : fleet.obstacles) {
      world.push_back(sensing::box(o.centre, o.heading_rad, o.length_m, o.width_m));
    }
    // OMPL draws from one process-wide generator: seeded once, per vehicle.
    const std::uint64_t seed = static_cast<std::uint64_t>(cfg.get_int("fleet.seed")) * 7919U + id;
    escape::KinodynamicPlanner::set_seed(static_cast<unsigned long>(seed));
    onboard.enable_sensor_layer(std::move(world), sensor_layer_params(cfg), seed);
  }

  const auto participant_config =
    runtime::participant_config(cfg, name, runtime::Role::Vehicle, static_cast<int>(id));
  auto participant = mw::make_participant(participant_config);
  spdlog::info("{} on {} ({}): {} crossroads to pass, {:.0f} m, departs at t={:.1f} s, vendor {}",
               trip.dynamic_obstacle ? "dynamic obstacle" : "agent", cfg.get_string("map"), name,
               onboard.itinerary().crossroads().size(), onboard.itinerary().length_m(),
               trip.depart_s, mw::to_string(participant->vendor()));
  if (scenario::has_short_dead_end_turn(*fleet.city, trip.route)) {
    // Drawn trips avoid this; a pinned one (fleet.trips) or a start lane with no other way on
    // may not.
    spdlog::warn("the route turns round in a dead end too short for its U-turn loop: the car is "
                 "not back on its lane by the stop line of the way out, and waits there across "
                 "the lane where cars turn into the dead end (scenario::has_short_dead_end_turn)");
  }

  // Who hears whom (docs/ARCHITECTURE.md): the state goes into the tile the car is in, the
  // route and platoon messages into every tile of the itinerary; the car reads the tiles near
  // it, and the orders and slot tables in the tiles of the crossroads it will pass. ACKs and
  // releases stay in the default partition (their readers are the owners, a few).
  // The itinerary changes when the route layer replans (onboard.route_seq()); the object
  // stays the same.
  const auto & itinerary = onboard.itinerary();
  auto itinerary_tiles =
    loc ? loc->tiling.tiles_along(itinerary.points(), 0.0) : std::set<locality::Tile>{};
  mw::EndpointOptions on_itinerary{runtime::partitions_of(loc, itinerary_tiles)};
  std::optional<locality::Neighbourhood> hood;
  if (loc) {
    hood.emplace(loc->tiling, loc->hearing_m);
    hood->update(itinerary.position(onboard.s_m()));
  }
  const auto heard = [&] { return hood ? hood->partitions() : std::vector<std::string>{}; };
  const auto coordinated = [&] { return runtime::crossroad_partitions(loc, *fleet.city, itinerary); };
  const auto order_arrived = std::make_shared<mw::Wakeup>();
  runtime::Rejoining<Endpoints> ep(participant_config, std::move(participant), [&](mw::ParticipantPtr p) {
    return std::make_unique<Endpoints>(std::move(p), on_itinerary, heard(), coordinated(), order_arrived);
  });
  // Discovery runs from here on. The deploy script sets sim time 0 once every process has had
  // time to start and discover the others; a process that made its endpoints only after that
  // (started late on a loaded host) departs only once discovery around it has settled.
  const auto endpoints_made = std::chrono::steady_clock::now();
  // The state writer of the tile the car is in, made `lookahead_m` before it gets there.
  const auto state_partition = [&](double s_m) -> std::string {
    if (!loc) {
      return {};
    }
    std::set<std::string> keep;
    for (double ds = 0.0; ds <= loc->lookahead_m; ds += 0.25 * loc->tiling.tile_m()) {
      const double s = std::min(s_m + ds, itinerary.length_m());
      keep.insert(locality::Tiling::partition(loc->tiling.tile_of(itinerary.position(s))));
    }
    const std::string here = locality::Tiling::partition(loc->tiling.tile_of(itinerary.position(s_m)));
    keep.insert(here);
    ep->state_pub.retain(keep);
    for (const auto & p : keep) {
      ep->state_pub.prepare(p);
    }
    return here;
  };
  state_partition(onboard.s_m());
  if (loc) {
    spdlog::info("locality: {} m tiles, hears {} m: {} tiles on the itinerary, reads {} now",
                 loc->tiling.tile_m(), loc->hearing_m, itinerary_tiles.size(), heard().size());
  }

  const core::SimClock clock = runtime::make_clock(cfg);
  bool settled = clock.now_s() < 0.0;  // made the endpoints within the start-up allowance
  runtime::SimTicker ticker(clock, cfg.get_double("vehicle.control_rate_hz"));
  const double state_period = 1.0 / cfg.get_double("fleet.state_rate_hz");
  const double max_trip_s = cfg.get_double("vehicle.max_trip_s");
  const double route_period = cfg.get_double("vehicle.route_period_s");
  ep->route_pub->publish(onboard.route_message(clock.now_s()));
  double next_route_s = clock.now_s() + route_period;

  double next_state_s = -1e300;
  std::uint32_t platoon_leader = wire::kNone;
  double late_leader_logged_s = -1e300;
  // Who held us last, and where: logged when that changes (not each time the same car holds us
  // again at the same place, which it may do every other step while the two cars creep).
  std::tuple<std::uint32_t, std::uint32_t, long> held_by_logged{wire::kNone, wire::kNone, 0};
  bool refused = false;  // the car has stood at a stop line, not going in, since refused_since_s
  double refused_since_s = 0.0;
  double refusal_logged_s = -1e300;
  RefusalLog refusals;
  double last_s = ticker.next();
  const double control_period = 1.0 / cfg.get_double("vehicle.control_rate_hz");
  double car_time_s = last_s;  // the sim time the car has been simulated to
  bool announced_departure = false;
  int writers_renewed = 0;
  int ownership_readers_renewed = 0;
  double ownership_renewed_s = -1e300;
  double renewed_s = -1e300;
  int unheard_streak = 0;  // renewals since the owner last listed us
  int ownerless_streak = 0;  // repairs since an owner last held the crossroad ahead
  bool dodging = false;
  std::uint32_t route_seq = onboard.route_seq();
  int result = runtime::kExitFailure;
  std::string outcome = "stopped";
  // After a rejoin: the state writers of the tiles ahead, and our route and state at once.
  const auto announce_anew = [&](double now) {
    state_partition(onboard.s_m());
    ep->route_pub->publish(onboard.route_message(now));
    next_route_s = now + route_period;
    next_state_s = now;
  };
  // Heartbeats first: orders are taken only from a crossroad's current owner. `now` is the sim
  // time of the car's state, which the ACK reports.
  const auto answer_orders = [&](double now) {
    for (const auto & h : ep->ownership->take()) {
      onboard.on_ownership(h);
    }
    for (const auto & o : ep->orders.take()) {
      if (auto ack = onboard.on_order(o, now)) {
        ep->ack_pub.publish(*ack);
        spdlog::debug("order {} of crossroad {} from owner {}: ACK", o.order_seq, o.crossroad_id,
                      o.owner_id);
      } else if (const auto & r = onboard.refused_order();
                 r && r->t_s == now && r->order_seq == o.order_seq && r->owner == o.owner_id) {
        refusals.add(*r);
      }
    }
  };
  while (!runtime::stop_requested()) {
    const auto tick = ticker.next_or(*order_arrived);
    if (!tick) {
      // Between ticks: polled at the tick, the answer waited up to a period (50 ms at 20 Hz),
      // which was most of the coordination round trip.
      answer_orders(car_time_s);
      continue;
    }
    const double now = *tick;
    if (ep.rejoin_if_stalled(clock.now_s())) {
      announce_anew(clock.now_s());
    }
    if (onboard.departed() && !onboard.ended() && now - car_time_s > kMaxStepS) {
      // The process did not run for a while (a Fast DDS vehicle of a Krems run stood 7 s on the
      // loaded 2 cores, then moved on 0.2 s: its car had stopped dead in sim time, reporting
      // 9.5 m/s, and the car behind ran into it). Time is shared: meanwhile the car made its
      // emergency stop, which is what the others assume of a car that fell silent (a car that
      // drove on under its laws instead cost so much CPU to catch up, 134 steps in 37 s of wall
      // time, that the stalls cascaded). Bounded: beyond kMaxCatchUpS the car stands anyway.
      const double stalled = now - car_time_s;
      const double v_before = onboard.v_mps();
      for (double t = std::max(car_time_s, now - kMaxCatchUpS); now - t > control_period + 1e-9;
           t += control_period) {
        onboard.brake_blind(t, control_period);
      }
      spdlog::warn("t={:.2f} s: the control loop stalled {:.2f} s; the car braked blind from "
                   "{:.1f} to {:.1f} m/s meanwhile", now, stalled, v_before, onboard.v_mps());
      last_s = now - control_period;
    }
    for (const auto & r : ep->routes.take()) {
      onboard.on_route(r);
    }
    for (const auto & s : ep->states.take()) {
      onboard.on_state(s, now);
    }
    answer_orders(now);  // before the slot tables, which are taken from the owners too
    for (const auto & a : ep->slots.take()) {
      onboard.on_slots(a, now);
    }
    for (const auto & m : ep->platoon_msgs.take()) {
      onboard.on_platoon(m, now);
    }
    if (!settled) {
      const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - endpoints_made).count();
      settled = discovery.update(elapsed, ep->states.matched_writers(),
                                 ep->state_pub.matched_readers(state_partition(onboard.s_m())));
      if (settled) {
        const auto say = discovery.timed_out() ? spdlog::level::warn : spdlog::level::info;
        spdlog::log(say, "t={:.1f} s: process started late; DDS discovery {} after {:.1f} s wall "
                    "({} state writers and {} state readers matched, the last {:.1f} s after the "
                    "endpoints were made)", now,
                    discovery.timed_out() ? "still matching at the bound, departing anyway" : "settled",
                    elapsed, discovery.matched_writers(), discovery.matched_readers(),
                    discovery.last_match_s());
        if (!onboard.departed() && now > trip.depart_s) {
          spdlog::warn("t={:.1f} s: departure held {:.1f} s past its time for DDS discovery", now,
                       now - trip.depart_s);
        }
      }
    }
    onboard.hold_departure(!settled);
    // The step takes the car from now to now + dt: its state is stamped with that instant.
    const double dt = std::min(now - last_s, kMaxStepS);
    onboard.step(now, dt);
    const double stepped = now + dt;
    last_s = now;
    car_time_s = stepped;
    if (hood && hood->update(itinerary.position(onboard.s_m()))) {
      ep->states.set_partitions(hood->partitions());
      ep->routes.set_partitions(hood->partitions());
      ep->platoon_msgs.set_partitions(hood->partitions());
      spdlog::debug("t={:.1f} s: now reading {} tiles", now, hood->tiles().size());
    }
    for (const auto & r : onboard.take_releases()) {
      ep->release_pub.publish(r);
    }
    if (onboard.route_seq() != route_seq) {
      route_seq = onboard.route_seq();
      std::string closed;
      for (const auto e : onboard.closed_lanes()) {
        closed += (closed.empty() ? "" : ", ") + std::to_string(e);
      }
      spdlog::info("t={:.1f} s: a lane of the route is closed (range sensor; closed lanes seen: {}): "
                   "new route {} by D* Lite, {:.0f} m, {} crossroads to pass", now, closed,
                   route_seq, itinerary.length_m(), itinerary.crossroads().size());
      if (loc) {
        ep->orders.set_partitions(coordinated());
        ep->slots.set_partitions(coordinated());
        const auto tiles = loc->tiling.tiles_along(itinerary.points(), 0.0);
        if (!std::includes(itinerary_tiles.begin(), itinerary_tiles.end(), tiles.begin(), tiles.end())) {
          itinerary_tiles.insert(tiles.begin(), tiles.end());
          on_itinerary = mw::EndpointOptions{runtime::partitions_of(loc, itinerary_tiles)};
          ep->route_pub.emplace(*ep->participant, on_itinerary);
          ep->platoon_pub.emplace(*ep->participant, on_itinerary);
        }
      }
      ep->route_pub->publish(onboard.route_message(now));
      next_route_s = now + route_period;
      next_state_s = now;  // the state with the new version follows at once (owners match the two)
    }
    // In a fleet without owners nobody could claim a crossroad: nothing to repair.
    const auto unheard = params.owners > 0 ? onboard.unheard_by_owner(now) : std::nullopt;
    const double unheard_s = unheard ? now - unheard->since_s : 0.0;
    if (!unheard || unheard->owner != wire::kNone) {
      ownerless_streak = 0;
    }
    if (!unheard) {
      unheard_streak = 0;
    } else if (unheard->owner == wire::kNone) {
      // The ownership reader never matched that owner's writer, or lost it. A new reader is
      // matched from scratch, and the topic is latched, so the owner's last heartbeat comes with
      // the match. If the owner still is not heard one period later, the two participants have
      // lost each other (N = 150 on the starved machine: a car and an owner stopped hearing
      // each other at t = 21 s, neither stalled, and 14 new readers did not bring the owner
      // back): the car rejoins the domain. At most once a period, each time after twice the
      // wait before (repair_wait_s): a new participant must discover the owners anew, which
      // takes long on a starved machine (rejoining every 5 s, a first version of this repair
      // rejoined 121 times by t = 35 s in an N = 150 run).
      if (unheard_s >= kRenewUnheardAfterS &&
          now - ownership_renewed_s >= repair_wait_s(kRenewOwnershipReaderAfterS, ownerless_streak)) {
        ownership_renewed_s = now;
        const std::string why = fmt::format(
          "no owner has held crossroad {} for {:.1f} s as far as we know ({}), {:.0f} m before its "
          "stop line", unheard->crossroad, unheard_s,
          describe_claim(onboard.ownership().claim_on(unheard->crossroad), now), unheard->to_stop_m);
        if (ownerless_streak++ == 0) {
          ++ownership_readers_renewed;
          ep->ownership.emplace(*ep->participant);
          spdlog::warn("t={:.1f} s: {}: ownership reader made anew", now, why);
        } else {
          ep.rejoin(now, why);
          announce_anew(now);
        }
      }
    } else if (unheard_s >= kRenewUnheardAfterS &&
               now - renewed_s >= repair_wait_s(kRenewUnheardAfterS, unheard_streak)) {
      renewed_s = now;
      const std::string why =
        fmt::format("owner {} has not heard us for {:.1f} s, {:.0f} m before the stop line of its "
                    "crossroad {} (its heartbeats do not list us)", unheard->owner, unheard_s,
                    unheard->to_stop_m, unheard->crossroad);
      if (unheard_streak++ == 0) {
        // An endpoint match that never came (a writer made while discovery was busy): new
        // writers are discovered from scratch; if that does not do, the participant rejoins.
        ++writers_renewed;
        const int matched_before = ep->state_pub.matched_readers(state_partition(onboard.s_m()));
        ep->state_pub.renew();
        state_partition(onboard.s_m());
        ep->route_pub.emplace(*ep->participant, on_itinerary);
        ep->route_pub->publish(onboard.route_message(now));
        next_route_s = now + route_period;
        next_state_s = now;
        spdlog::warn("t={:.1f} s: {}; state and route writers made anew ({} state readers matched "
                     "before)", now, why, matched_before);
      } else {
        ep.rejoin(now, why);
        announce_anew(now);
      }
    }
    if (!onboard.cut_off().empty()) {
      outcome = "goal cut off: " + onboard.cut_off();
      spdlog::error("t={:.1f} s: {}; the trip ends here (s={:.1f} m)", now, outcome, onboard.s_m());
      break;
    }
    if (onboard.late_leader() && onboard.late_leader()->t_s != late_leader_logged_s) {
      const auto & l = *onboard.late_leader();
      late_leader_logged_s = l.t_s;
      spdlog::warn("t={:.1f} s: vehicle {} found {:.1f} m ahead in our lane, inside our stopping "
                   "distance {:.1f} m at {:.1f} m/s (its states heard for {:.1f} s)", l.t_s, l.id,
                   l.gap_m, l.stop_m, l.v_mps, l.heard_for_s);
    }
    if (const auto & h = onboard.held_by()) {
      const std::tuple<std::uint32_t, std::uint32_t, long> key{h->vehicle_id, h->crossroad_id,
                                                               std::lround(h->hold_s_m)};
      if (key != held_by_logged) {
        held_by_logged = key;
        if (h->crossroad_id != wire::kNone) {
          spdlog::info("t={:.1f} s: gives way to vehicle {} at crossroad {} (stop point s={:.1f} m)",
                       now, h->vehicle_id, h->crossroad_id, h->hold_s_m);
        } else {
          spdlog::info("t={:.1f} s: holds before a lane exit (s={:.1f} m) for vehicle {}, which is "
                       "in or coming into its sweep", now, h->hold_s_m, h->vehicle_id);
        }
      }
    }
    // A car that stands at a stop line for long says why, now and then: the one line that tells
    // a car waiting for its turn from one that waits for a slot it can never meet.
    if (const auto & r = onboard.entry_refusal()) {
      if (!refused) {
        refused = true;
        refused_since_s = now;
      }
      const double since = refused_since_s;
      if (now - since >= kLongRefusalS && now - refusal_logged_s >= kRefusalLogPeriodS) {
        refusal_logged_s = now;
        spdlog::info("t={:.1f} s: waits at the stop line of crossroad {} for {:.0f} s: {}{}", now,
                     r->stop_line_of, now - since, describe(*r),
                     r->why == vehicle::Onboard::EntryRefusal::Why::NoSlot
                       ? " (" + owner_view(onboard, r->crossroad_id, now) + ")" : std::string());
      }
    } else {
      refused = false;
    }
    if (onboard.platooning().leader_id() != platoon_leader) {
      platoon_leader = onboard.platooning().leader_id();
      if (platoon_leader != wire::kNone) {
        spdlog::info("t={:.1f} s: platooning behind vehicle {} (platoon {})", now, platoon_leader,
                     onboard.platooning().platoon_id());
      } else {
        spdlog::info("t={:.1f} s: left the platoon", now);
      }
    }
    for (const auto & m : onboard.take_platoon_messages()) {
      ep->platoon_pub->publish(m);
      spdlog::debug("platoon event {} to {} (platoon {})", static_cast<int>(m.event), m.target_id,
                    m.platoon_id);
    }
    if (onboard.dodging() != dodging) {
      dodging = onboard.dodging();
      const auto c = onboard.counters();
      if (dodging) {
        spdlog::info("t={:.1f} s: Dodge at s={:.1f} m: escape around a blocked lane (escape "
                     "solves so far {}, of which failed {})", now, onboard.s_m(),
                     c.escape_failures + c.dodges, c.escape_failures);
      } else {
        spdlog::info("t={:.1f} s: Dodge over at s={:.1f} m ({} escapes, {} of them cut short by "
                     "the grid), control back to the interrupted layer",
                     now, onboard.s_m(), c.dodges, c.dodges_aborted);
      }
    }
    if (onboard.departed() && !announced_departure) {
      announced_departure = true;
      spdlog::info("departed at t={:.2f} s", onboard.departure_s());
    }
    // Routes are latched, but a reader can still lose one (fault injection, a reader made
    // after the writer's last sample was replaced): announced again every route_period_s.
    if (now >= next_route_s) {
      ep->route_pub->publish(onboard.route_message(now));
      next_route_s = now + route_period;
    }
    if (onboard.departed() && now >= next_state_s) {
      ep->state_pub.publish(onboard.state_message(stepped), state_partition(onboard.s_m()));
      next_state_s = now + state_period;
    }
    if (onboard.ended()) {
      // END is sent a few times: the state topic is best effort.
      for (int i = 0; i < 3; ++i) {
        ep->state_pub.publish(onboard.state_message(stepped), state_partition(onboard.s_m()));
      }
      result = runtime::kExitOk;
      outcome = "arrived";
      break;
    }
    if (onboard.departed() ? now - onboard.departure_s() > max_trip_s : now > trip.depart_s + max_trip_s) {
      outcome = "gave up after vehicle.max_trip_s";
      spdlog::error("not arrived {:.0f} s after departure (s={:.1f} of {:.1f} m); giving up", max_trip_s,
                    onboard.s_m(), onboard.itinerary().length_m());
      break;
    }
  }
  const auto & c = onboard.counters();
  const double trip_s = onboard.arrival_s() - onboard.departure_s();
  if (result == runtime::kExitOk) {
    spdlog::info("arrived at t={:.2f} s: trip {:.1f} s (free flow {:.1f} s), {} crossings, {} orders, "
                 "{} slots given back, stopped {:.1f} s",
                 onboard.arrival_s(), trip_s, onboard.free_flow_s(), c.crossings, c.orders,
                 c.slots_given_up, c.stopped_time_s);
  } else if (runtime::stop_requested()) {
    spdlog::warn("stop requested before arrival (s={:.1f} of {:.1f} m)", onboard.s_m(),
                 onboard.itinerary().length_m());
  }
  nlohmann::json j = {{"vehicle_id", id},
                      {"kind", trip.dynamic_obstacle ? "dynamic" : "agent"},
                      {"vendor", mw::to_string(ep->participant->vendor())},
                      {"outcome", outcome},
                      {"arrived", result == runtime::kExitOk},
                      {"departed", onboard.departed()},
                      {"departure_s", onboard.departure_s()},
                      {"arrival_s", onboard.arrival_s()},
                      {"trip_s", result == runtime::kExitOk ? trip_s : -1.0},
                      {"free_flow_s", onboard.free_flow_s()},
                      {"route_m", onboard.itinerary().length_m()},
                      {"crossroads_on_route", onboard.itinerary().crossroads().size()},
                      {"orders", c.orders},
                      {"acks", c.acks},
                      {"slots", c.slots},
                      {"slots_given_up", c.slots_given_up},
                      {"orders_rejected", c.orders_rejected},
                      {"slot_tables_rejected", c.slot_tables_rejected},
                      {"heartbeats_rejected", c.heartbeats_rejected},
                      {"crossings", c.crossings},
                      {"crossings_decided_together", c.crossings_decided_together},
                      {"stop_lines_run", c.stop_lines_run},
                      {"writers_renewed", writers_renewed},
                      {"ownership_readers_renewed", ownership_readers_renewed},
                      {"rejoins", ep.rejoins()},
                      {"crossroad_coordinations", c.crossroad_coordinations},
                      {"crossroads_ordered", c.crossroads_ordered},
                      {"coordination_time_s", c.coordination_time_s},
                      {"coordination_max_s", c.coordination_max_s},
                      {"platoon_coordinations", c.platoon_coordinations},
                      {"platoon_merges", c.platoon_merges},
                      {"leaders_found_late", c.leaders_found_late},
                      {"silent_cars_kept", c.silent_cars_kept},
                      {"lane_exits", c.lane_exits},
                      {"lane_exit_waits", c.lane_exit_waits},
                      {"lane_exit_holds_unclear", c.lane_exit_holds_unclear},
                      {"platoon_time_s", c.platoon_time_s},
                      {"stopped_time_s", c.stopped_time_s},
                      {"planning", {{"plans", c.plans},
                                    {"plans_fixed", c.plans_fixed},
                                    {"plans_split", c.plans_split},
                                    {"plan_failures", c.plan_failures},
                                    {"plan_time_median_ms", c.plan_time_median_ms},
                                    {"plan_time_p99_ms", c.plan_time_p99_ms},
                                    {"plan_time_max_ms", c.plan_time_max_ms},
                                    {"lateral_max_m", c.lateral_max_m},
                                    {"itinerary_offset_max_m", c.itinerary_offset_max_m}}},
                      {"sensor_layer", {{"enabled", !fleet.obstacles.empty()},
                                        {"scans", c.scans},
                                        {"blockages", c.blockages},
                                        {"dodges", c.dodges},
                                        {"dodges_completed", c.dodges_completed},
                                        {"dodges_aborted", c.dodges_aborted},
                                        {"dodges_deferred", c.dodges_deferred},
                                        {"escape_failures", c.escape_failures},
                                        {"lane_blocked", c.lane_blocked},
                                        {"replans", c.replans},
                                        {"closed_lanes", onboard.closed_lanes()},
                                        {"escape_plan_median_ms", c.escape_plan_median_ms},
                                        {"escape_plan_p99_ms", c.escape_plan_p99_ms},
                                        {"escape_plan_ms", onboard.sensor_layer()
                                                             ? onboard.sensor_layer()->escape_times_ms()
                                                             : std::vector<double>{}}}},
                      {"control_ticks_missed", ticker.missed()},
                      {"control_ticks_missed_before_start", ticker.missed_before_start()},
                      {"control_misses", [&ticker] {
                         // [sim s of the late tick, ticks skipped]: when, not only how many.
                         auto a = nlohmann::json::array();
                         for (const auto & m : ticker.misses()) {
                           a.push_back({m.at_s, m.ticks});
                         }
                         return a;
                       }()},
                      {"neighbourhood_changes", ep->states.changes()},
                      {"state_writers", ep->state_pub.writers()}};
  runtime::write_output(cfg, "vehicles/" + name + ".json", j);
  runtime::write_traffic_stats(cfg, name, ep->participant->vendor(), ep.traffic());
  return result;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"coopnav-vehicle: one vehicle of the fleet (agent or dynamic obstacle) as its own "
               "process. Its trip comes from map, fleet.* and vehicle.id; it publishes its state "
               "and route, answers coordination orders and crosses crossroads in its slots.\n"
               "Exit codes: 0 arrived, 1 not arrived (stopped or gave up), 2 bad configuration, "
               "3 runtime error."};
  return coopnav::runtime::run_process("coopnav-vehicle", app, argc, argv, run_vehicle);
}
