#ifndef COOPNAV__VEHICLE__ONBOARD_HPP_
#define COOPNAV__VEHICLE__ONBOARD_HPP_

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coopnav/kinematics/car_model.hpp"
#include "coopnav/kinematics/car_params.hpp"
#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/priority/travel_time.hpp"
#include "coopnav/routing/dstar_lite.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/tiji/lane_exits.hpp"
#include "coopnav/tiji/params.hpp"
#include "coopnav/tiji/setup.hpp"
#include "coopnav/traffic/ownership_table.hpp"
#include "coopnav/traffic/traffic_picture.hpp"
#include "coopnav/vehicle/platooning.hpp"
#include "coopnav/vehicle/sensor_layer.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::vehicle
{

/// Parameters of the onboard laws. length_m, width_m, rear_axle_offset_m and a_max_mps2 must
/// equal those of the car model given to Onboard (the constructor checks it).
struct OnboardParams
{
  /// Owners are the configured infrastructure processes, ids 0 .. owners - 1 (active and
  /// standby): a heartbeat from an id beyond them owns nothing. 0 = any id.
  std::uint32_t owners{0};
  double length_m{4.0};
  double width_m{1.8};
  double rear_axle_offset_m{0.8};  ///< rear bumper to rear axle (l-psi control point)
  double a_max_mps2{2.0};
  /// Stop laws plan with this share of a_max, so a late decision still has braking left.
  double plan_brake_fraction{0.8};
  double lateral_accel_mps2{2.0};
  double stop_margin_m{1.0};       ///< front bumper stops this far before a stop line
  double min_gap_m{2.5};
  double headway_s{0.8};
  double follow_range_m{80.0};
  double entry_slack_s{1.5};
  double spawn_clear_m{20.0};      ///< nobody this close to the spawn point, or wait
  PlatoonParams platoon;
  double platoon_k_l{0.5};         ///< l-psi gain on the separation [1/s]
  double platoon_d_m{1.5};         ///< l-psi control point ahead of the rear axle [m]
  double replan_period_s{0.2};     ///< a new local Tiji plan (MDL or CDL) this often [s]
  /// MDL horizon: what the car covers in this time at its speed (or the laws' target speed,
  /// if higher), between plan_horizon_min_m and tiji.horizon_m. A slow car needs no 25 m
  /// plan, and a short one keeps t_g, hence the cost of a plan, bounded.
  double plan_horizon_s{2.0};
  double plan_horizon_min_m{6.0};
  /// Tiji iterations per plan onboard (the smaller of this and tiji.i_max). A plan that
  /// converges needs a few; one that cannot spends them all, in each restart. Measured on the
  /// default fleet and 30 Krems vehicles: the same failures, trips and lateral deviation with
  /// 10 as with 40, and the worst per-vehicle p99 of plan CPU time 4 ms instead of 41 ms.
  int plan_iterations_max{10};
};

/// What the onboard stack did, for the vehicle's result file and the run summary.
struct OnboardCounters
{
  int orders{0};            ///< coordination orders addressed to this vehicle
  int acks{0};
  int slots{0};             ///< crossing slots received
  /// Orders refused because their sender was not the crossroad's current owner (by the
  /// ownership heartbeats heard; docs/ARCHITECTURE.md "Protocol invariants").
  int orders_rejected{0};
  /// Slot tables refused: not from the current owner, older than one already taken (late,
  /// reordered or replayed), or giving us an impossible slot (exit not after entry, or
  /// outside [now - 60 s, now + 1 h]).
  int slot_tables_rejected{0};
  int heartbeats_rejected{0};  ///< from an id that is no configured owner (OnboardParams::owners)
  int slots_given_up{0};    ///< slots not met and handed back
  int crossings{0};         ///< crossroads crossed with a slot
  /// Commitments to two or more crossroads at once (a stop line the car could not stop
  /// before once in the region before it; Onboard::decided_with).
  int crossings_decided_together{0};
  /// Regions the front entered without having decided to (a stop law that could not hold);
  /// each is a fault of the laws, however it ends.
  int stop_lines_run{0};
  /// Crossroads where it was coordinated with others (the thesis's "crossroad coordination":
  /// an order naming several vehicles, or a slot table with another slot within
  /// kConflictWindowS of ours). A crossing alone still needs a slot but is not counted.
  int crossroad_coordinations{0};
  int crossroads_ordered{0};       ///< crossroads where any order reached it
  double coordination_time_s{0.0}; ///< total time in Coordination-crossing at counted crossroads
  double coordination_max_s{0.0};  ///< longest single crossroad coordination (order -> release)
  double stopped_time_s{0.0};      ///< time at standstill after departure
  /// Cars ahead in our lane first found (or found again) closer than our stopping distance
  /// at full braking plus the minimum gap: heard too late (a state writer or reader not yet
  /// matched after a tile change, lost states) or cut in at a crossroad. Each is logged.
  int leaders_found_late{0};
  /// Cars last heard standing that we stopped hearing while an owner still heard them: kept
  /// where they stood past the 30 s after which a silent car is forgotten (once per silence).
  int silent_cars_kept{0};
  int platoon_coordinations{0};    ///< platoons joined as a follower (accepted joins)
  int platoon_merges{0};           ///< joins that brought our own followers along
  double platoon_time_s{0.0};      ///< total time as a platoon follower
  // Local planning (Tiji, DL-Tiji) and the simulated car.
  /// Stretches of the route where the body leaves its lane on a street (bends sharper than
  /// the car turns inside its lane, turn loops), each guarded by a hold before it (a replan
  /// adds those of its new route).
  int lane_exits{0};
  /// Of which the car found somebody in (or coming into) the stretch's sweep when it had to
  /// decide, and held before it.
  int lane_exit_waits{0};
  /// Guards with no hold within 25 m clear of the lanes beside (two cars meeting there may
  /// wait for each other).
  int lane_exit_holds_unclear{0};
  int plans{0};                    ///< local plans computed (free and fixed t_g)
  int plans_fixed{0};              ///< of which CDL plans with a fixed t_g (slot timing)
  int plans_split{0};              ///< of which DL-Tiji had to split the stretch (n > 1)
  int plan_failures{0};            ///< plans that did not succeed (J > epsilon or off the lane)
  double plan_time_median_ms{0.0}; ///< CPU time of one plan (thread CPU clock: no preemption) [ms]
  double plan_time_p99_ms{0.0};
  double plan_time_max_ms{0.0};
  /// Largest distance of the rear axle (the model's reference point, the point Tiji plans)
  /// from the corridor centreline, i.e. the lane centre line the car drives along [m].
  double lateral_max_m{0.0};
  /// Largest distance of the body centre from the raw itinerary polygon [m]: how far the
  /// reported pose is from the line along which the 1-D laws and the other vehicles measure
  /// arc lengths (the corridor rounds the polygon's corners).
  double itinerary_offset_max_m{0.0};
  // The sensor-driven layer (zero while it is off: no static obstacles in the run).
  int scans{0};                    ///< range scans inserted into the occupancy grid
  int blockages{0};                ///< blocked stretches of the lane ahead found by the grid
  int dodges{0};                   ///< escapes started (state Dodge)
  int dodges_completed{0};         ///< escapes driven to their end (control handed back)
  int dodges_aborted{0};           ///< escapes whose rest the grid blocked (the car brakes, plans anew)
  int escape_failures{0};          ///< escape solves without an exact solution
  int dodges_deferred{0};          ///< attempts put off: oncoming traffic, or no room before a stop
  int lane_blocked{0};             ///< blockages still blocked 40 m on (no escape is tried)
  /// Routes replanned (D* Lite) around a lane the grid shows closed: blocked at its mouth,
  /// past a crossroad not yet committed to, or all the way (40 m on).
  int replans{0};
  double escape_plan_median_ms{0.0};  ///< wall time of one escape solve [ms]
  double escape_plan_p99_ms{0.0};
};

/// The corridor a car drives along `itinerary` (built once per route): corners rounded as the
/// city's stop lines assume (map::driven_rounding of its StopLineParams: at most 2.5 m inside a
/// crossroad turn's corner, U-turns as forward-only loops), straight on past the goal.
tiji::Corridor vehicle_corridor(const map::Itinerary & itinerary, const map::StopLineParams & lines);

/// The onboard platform of one vehicle, without the middleware: the process feeds it the
/// messages it received and publishes what it returns. Its own car is simulated here.
///
/// The car is the car-like model of thesis eq 5.14 (kinematics::State, rear-axle reference),
/// integrated with RK4 every control step under controls that pass
/// kinematics::admissible_control (every bound at every step). It drives along a corridor
/// built once from its itinerary (vehicle_corridor: corners rounded as the city's stop lines
/// assume, U-turns as forward-only loops).
///
/// Layers, per control step:
/// - Speed laws (the safety layer, authority on speed): a target speed limited by the
///   curvature of the corridor ahead (and of the itinerary), by the car ahead and by stop
///   lines; behind a platoon leader also by the l-psi law, which never overrides the
///   car-following bound; before a crossroad by an approach envelope (no faster than the
///   pass's turn bound v_limit, braking at plan_brake_fraction * a_max) and, holding a slot,
///   by the slot's timing. An agent enters a crossroad only inside a slot from the
///   crossroad's owner (while that owner's lease holds), once even the fastest approach the laws allow could not be early and
///   it can be through before the slot ends; a dynamic obstacle only when the crossroad is
///   free of others and nobody with an earlier arrival is coming. Without a slot an agent
///   stops before the stop line: a lost or late message costs time, never a crossing.
/// - MDL (thesis §5.2.3): every replan_period_s a local Tiji plan from the actual state
///   (DL-Tiji splits only where plain Tiji fails), goal plan_horizon_s of travel ahead
///   (between plan_horizon_min_m and tiji.horizon_m), goal speed capped by the laws' target.
/// - CDL (thesis §5.4.4): while an agent with a slot is early for it, the plan has a fixed
///   t_g: it brings the car at the turn speed to the point where the laws decide (its braking
///   distance + 1 m before the stop line) at the time from which the laws' fastest approach
///   enters the region when the slot opens.
/// The plan gives the steering: zeta tracks the plan's phi at the distance travelled along
/// the plan (so a car the laws slow down still steers where the plan turns). The applied
/// acceleration is min(planned a, the laws' a), then bounded: the plan may only make the car
/// slower than the laws allow. Holding a slot it is not early for, or committed to a
/// crossroad, the car drives at the laws' pace (their a): the slot was sized for that.
/// A failed plan is counted; the car keeps the previous plan while it still covers the road
/// ahead (unless it was made while the laws held the car and they now let it go: it would
/// crawl on after the release), else it drives the best trajectory Tiji found (a standing car
/// still creeps).
/// - Lane exits (docs/ARCHITECTURE.md rule 8): where the corridor takes the body out of its
///   lane on a street, the car holds before it until its sweep there is clear.
///
/// Geometry: s_m() is the arc length along the raw itinerary of the body centre's projection
/// (searched near the previous one, never decreasing: the itinerary may pass a place twice;
/// where the corridor leaves the polygon, on a U-turn loop or a bend tighter than the car
/// turns, the corridor progress carries it on); front and rear are s_m() +- length / 2. The published VehicleState has the wire
/// convention of traffic::KnownVehicle: x, y = body centre (the rear axle plus
/// (length / 2 - rear_axle_offset) along theta), theta, phi, v, a of the simulated car, s as
/// above. The observer's collision check and the traffic picture read x, y that way.
/// Not thread-safe.
class Onboard
{
public:
  /// \throws std::invalid_argument if the geometry or a_max of `params` differs from `car`'s.
  /// The car's speed bound is the trip's (trip.v_max_mps).
  Onboard(const map::CityMap & city, const scenario::Trip & trip, const OnboardParams & params,
          const kinematics::CarParams & car = {}, const tiji::Params & tiji = {});

  /// Turns the sensor-driven layer on: a range sensor that sees `world` (the ground truth of
  /// the static obstacles), its occupancy grid, and Dodge (an OMPL escape around a blocked
  /// lane, then control back to the layer it interrupted). Off by default.
  void enable_sensor_layer(std::vector<sensing::Shape> world, const SensorLayerParams & params,
                           std::uint64_t seed);
  bool dodging() const { return dodging_; }
  /// Non-empty once the goal is cut off: the grid shows a lane of the route closed and D* Lite
  /// finds no way around it (the trip cannot be completed; the process ends it).
  const std::string & cut_off() const { return cut_off_; }
  /// The route's version (1, then one more per replan), as sent in VehicleState and
  /// RouteAnnouncement: the owners match the two.
  std::uint32_t route_seq() const { return route_seq_; }
  /// Lanes of the TG found closed so far (never routed through again).
  const std::set<std::uint32_t> & closed_lanes() const { return closed_lanes_; }
  /// The sensor-driven layer, nullptr while it is off.
  const SensorLayer * sensor_layer() const { return sdl_ ? &*sdl_ : nullptr; }

  /// Vehicles that start on our lane before us: we spawn only after we heard each on the road.
  void set_spawn_predecessors(std::vector<std::uint32_t> ids) { spawn_after_ = std::move(ids); }

  void on_state(const wire::VehicleState & state, double now_s);
  void on_route(const wire::RouteAnnouncement & route);
  /// \return the ACK to send (agents only, once per order).
  std::optional<wire::CoordinationAck> on_order(const wire::CoordinationOrder & order,
                                                double now_s);
  void on_slots(const wire::SlotAssignment & slots, double now_s);
  /// A crossroad owner's heartbeat: orders and slots are taken only from the current owner,
  /// and a slot is used only while its owner still holds the crossroad.
  void on_ownership(const wire::CrossroadOwnership & heartbeat);
  void on_platoon(const wire::PlatoonMessage & msg, double now_s);

  /// Advances the car from now_s by dt_s.
  void step(double now_s, double dt_s);
  /// Advances the car from now_s by dt_s under full braking along its plan, deciding nothing:
  /// its emergency stop while its control loop stalled (what the others assume of a car that
  /// fell silent).
  void brake_blind(double now_s, double dt_s);

  bool departed() const { return departed_; }
  bool ended() const { return ended_; }
  bool dynamic_obstacle() const { return trip_.dynamic_obstacle; }
  std::uint32_t id() const { return trip_.vehicle_id; }
  wire::VehicleState state_message(double now_s);
  wire::RouteAnnouncement route_message(double now_s) const;
  /// Releases due since the last call (slots used or given back).
  std::vector<wire::Release> take_releases();
  /// Platoon handshake messages due since the last call.
  std::vector<wire::PlatoonMessage> take_platoon_messages() { return platooning_.take_outgoing(); }

  /// While held, the car does not depart even at its departure time (its process is not yet
  /// ready to hear the traffic: endpoint discovery still running).
  void hold_departure(bool hold) { hold_departure_ = hold; }
  /// The counters, with the plan time statistics computed from the plans so far.
  OnboardCounters counters() const;
  /// The latest car ahead found inside our stopping distance (counted in leaders_found_late).
  struct LateLeader
  {
    std::uint32_t id{0};
    double t_s{0.0};
    double gap_m{0.0};       ///< bumper to bumper when found
    double stop_m{0.0};      ///< our stopping distance then (full braking + min gap)
    double v_mps{0.0};       ///< our speed then
    double heard_for_s{0.0}; ///< since its states (re)appeared in our traffic picture
  };
  const std::optional<LateLeader> & late_leader() const { return late_leader_; }
  /// The car that held us back at the last step, and where: what a standoff is made of
  /// (each of two cars held by the other), so the process logs it when it changes.
  struct HeldBy
  {
    std::uint32_t vehicle_id{0};
    std::uint32_t crossroad_id{wire::kNone};  ///< giving way before this crossroad's stop line,
                                              ///< or kNone: holding before a lane exit
    double hold_s_m{0.0};                     ///< where our front holds [m of itinerary]
  };
  const std::optional<HeldBy> & held_by() const { return held_by_; }
  /// Why the car did not go at the last step when it decided at a stop line and stayed: the
  /// first crossroad decided with it that refused, and the figures that refused it.
  struct EntryRefusal
  {
    enum class Why {
      HeldAtLaneExit,  ///< a lane exit guard holds at this stop line
      BoxBlocked,      ///< the car ahead stands less than a car length past the exit
      NoSlot,
      OwnerLapsed,     ///< the slot's owner does not hold the crossroad as far as we know
      TooEarly,        ///< a_s: the earliest the front gets there; b_s: when the slot opens
      TooLate,         ///< a_s: now; b_s: the last moment the slot may be entered
      CannotClear,     ///< a_s: the earliest the car is out; b_s: when the slot ends
      GivesWay,        ///< to `other`, inside or coming into the region
    };
    std::uint32_t stop_line_of{wire::kNone};  ///< the crossroad whose stop line holds us
    std::uint32_t crossroad_id{wire::kNone};  ///< the one that refused
    Why why{Why::NoSlot};
    double a_s{0.0};
    double b_s{0.0};
    std::uint32_t other{wire::kNone};
  };
  const std::optional<EntryRefusal> & entry_refusal() const { return entry_refusal_; }
  /// The latest order refused because its sender did not own the crossroad as far as we knew
  /// (counted in orders_rejected), with what our ownership table held for that crossroad.
  struct RefusedOrder
  {
    double t_s{0.0};
    std::uint32_t owner{0};
    std::uint32_t crossroad{0};
    std::uint64_t order_seq{0};
    /// Our latest claim on the crossroad (nullopt: no heartbeat ever named it).
    std::optional<traffic::OwnershipTable::Claim> claim;
  };
  const std::optional<RefusedOrder> & refused_order() const { return refused_order_; }
  /// The owner of the next crossroad to coordinate, while the car's front is within
  /// kHearingCheckM of its stop line and that owner's heartbeats do not list the car among
  /// those it hears: it cannot order us, and without an order we wait at the stop line for
  /// good (a Krems CI run: a late-started car stood there for the rest of the run). Also
  /// when no heartbeat ever claimed that crossroad, or its last claim lapsed five leases ago
  /// (owner wire::kNone): a car whose ownership reader never matched one owner's writer, or
  /// lost it, waits just as long (N = 150, session 33: it heard one owner of two). A claim that
  /// lapsed lately (an owner that stalled, a standby taking over) is not reported. Watched
  /// after each step; nullopt while the owner hears us, or no such crossroad is near.
  struct Unheard
  {
    std::uint32_t owner{0};  ///< wire::kNone: no owner known
    std::uint32_t crossroad{0};
    double since_s{0.0};    ///< unheard since (sim s)
    double to_stop_m{0.0};  ///< from our front bumper to the stop line now, >= 0
  };
  std::optional<Unheard> unheard_by_owner(double now_s);
  const Platooning & platooning() const { return platooning_; }
  /// Who holds which crossroad and whom each owner hears, from the owners' heartbeats.
  const traffic::OwnershipTable & ownership() const { return ownership_; }
  const map::Itinerary & itinerary() const { return itinerary_; }
  double departure_s() const { return departure_s_; }
  double arrival_s() const { return arrival_s_; }
  /// Trip time alone on the road at top speed (the delay reference of the study).
  double free_flow_s() const;
  double s_m() const { return s_; }
  double v_mps() const { return v_; }
  /// The simulated car (rear-axle reference) and the control applied over the last step.
  const kinematics::State & car_state() const { return car_; }
  const kinematics::Control & last_control() const { return control_; }
  const kinematics::CarParams & car_params() const { return car_params_; }
  /// The drivable corridor (extended straight beyond the itinerary's end) and the rear
  /// axle's progress along it.
  const tiji::Corridor & corridor() const { return setup_.corridor(); }
  double corridor_s_m() const { return cs_; }
  /// The plan being executed (empty before the first).
  const kinematics::Trajectory & plan() const { return plan_.trajectory; }

private:
  struct Slot
  {
    std::uint32_t owner{0};
    std::uint64_t order_seq{0};
    double t_entry_s{0.0};
    double t_exit_s{0.0};
  };
  struct Pass
  {
    map::Itinerary::CrossroadPass where;
    std::optional<Slot> slot;
    std::uint64_t last_order_seq{0};
    std::uint32_t order_owner{wire::kNone};
    std::uint32_t slots_owner{wire::kNone};  ///< sender of the last slot table taken
    double slots_stamp_s{0.0};               ///< and its stamp (tables older are stale)
    /// Tables of this round or older are not for this pass: it was rebuilt by a replan, and
    /// they were computed for the route before.
    std::uint64_t min_order_seq{0};
    bool coordinated{false};  ///< an order reached us for this pass
    bool conflict{false};     ///< others were coordinated with us here
    double order_s{0.0};      ///< when the first order for this pass arrived
    bool committed{false};    ///< front past the point of no stopping, or in the region
    bool done{false};         ///< rear past the region
    double v_limit_mps{0.0};  ///< our speed bound through the region (turn curvature)
  };

  /// The plan being executed, with the distance along it at each sample.
  struct ActivePlan
  {
    kinematics::Trajectory trajectory;
    std::vector<double> distance_m;  ///< rear-axle path length from the first sample
    double t0_s{0.0};                ///< sim time of the first sample
    double travelled_m{0.0};         ///< distance the car has driven since t0
    bool success{false};
    bool fixed{false};               ///< a CDL plan with fixed t_g
    double v_target_mps{0.0};        ///< the laws' target speed it was made for
  };

  /// A stretch of our corridor where the body leaves its lane on a street (tiji::lane_exits,
  /// outside every crossroad box): the car goes into it only once nobody is or will be in its
  /// sweep while it is there (docs/ARCHITECTURE.md, rule 8).
  struct LaneExitGuard
  {
    double s_begin_m{0.0};    ///< rear axle's itinerary arc length where the body leaves the lane
    double s_end_m{0.0};      ///< ... and where it is back
    double hold_front_s{0.0}; ///< the front bumper holds here (before a crossroad's stop line
                              ///< when that comes first)
    std::uint32_t hold_at_pass{wire::kNone};  ///< the crossroad whose stop line it is, if so
    double v_limit_mps{0.0};  ///< our speed bound through the stretch (its curvature)
    std::vector<kinematics::PlacedFootprint> sweep;  ///< our body along the stretch
    core::Vec2 centre;        ///< of the sweep's bounding circle
    double radius_m{0.0};
    bool hold_clear{true};    ///< the hold is clear of the lanes' beside sweeps
    bool comes_back{false};   ///< the sweep passes near itself again (a turn loop)
    bool cleared{false};      ///< found clear at the last decision
    bool committed{false};    ///< decided for good (clear at the hold, or past it)
    bool waited{false};
  };
  /// Another car's itinerary, built from its route announcement (route_seq), and the corridor
  /// it drives along it (vehicle_corridor, as every car of the city builds its own), to
  /// predict where it drives.
  struct TheirItinerary
  {
    std::uint32_t route_seq{0};
    map::Itinerary itinerary;
    std::optional<tiji::Corridor> corridor;  ///< none if it cannot be built: the polygon then
    std::vector<double> itinerary_s;         ///< tiji::itinerary_s_along(corridor) every kTableStepM
  };

  /// The tables derived from the itinerary and its corridor (itinerary_s_of, turn_speed_mps,
  /// the lane-exit guards).
  void build_route_tables();
  /// The passes of the itinerary's crossroads, none crossed yet.
  std::vector<Pass> make_passes() const;
  /// Body-centre arc length at which the trip ends.
  double goal_s() const;
  /// The TG lane of our route that `block` closes, if a dodge cannot get past it and a
  /// crossroad not yet committed to lies before it: blocked at its mouth (a car would have
  /// to wait for it in the crossroad), or open-ended.
  std::optional<std::size_t> closed_route_lane(const Blockage & block) const;
  /// Route layer: D* Lite from the crossroad before route lane `index` to the goal lane with
  /// every closed lane blocked; the car drives on from where it is on the new route. Sets
  /// cut_off() if there is none.
  void reroute_around(std::size_t index, double now_s);
  double front() const { return s_ + 0.5 * params_.length_m; }
  double rear() const { return s_ - 0.5 * params_.length_m; }
  /// How far the front still drives to reach itinerary arc length s: the shorter of the
  /// itinerary's and the corridor's measure (negative once past it).
  double room_to(double s_front_m) const;
  Pass * next_pass();
  /// The first pass neither committed to nor done: the next stop line that must hold.
  Pass * next_open_pass();
  bool spawn_clear(double now_s) const;
  /// The sweeps of the lane exits the car is at or past on its spawn point are clear
  /// (lane_exit_blocker), so it may depart.
  bool start_clear_of_lane_exits(double now_s);
  /// The nearest vehicle ahead in our lane: arc length of its rear on our itinerary and its
  /// speed; nullopt if nobody is ahead within follow_range_m. One that fell silent counts
  /// as ahead until we are past its braking distance beyond its last pose.
  struct Leader
  {
    double rear_s{0.0};
    double v_mps{0.0};
    std::uint32_t id{0};
  };
  std::optional<Leader> leader(double now_s) const;
  /// Speed bound of the lateral-acceleration limit at arc length s (infinite on a straight).
  double turn_speed_mps(double s_m) const;
  /// Time until the rear is out of the pass's region at best (full acceleration, but no
  /// faster than the turn allows at its entry and inside it).
  double clear_time_s(const Pass & pass) const;
  /// Earliest arrival of the front at the pass's region the laws allow (full acceleration,
  /// but within the approach envelope of its turn bound).
  priority::Travel fastest_to_entry(const Pass & pass) const;
  /// The highest speed now from which that fastest approach reaches the region no earlier
  /// than t_left_s from now (0 if even a standstill would be early).
  double slot_pace_mps(const Pass & pass, double t_left_s) const;
  /// Pilot surveillance's view of the leader: kind, platoon and whether its route goes on
  /// where ours does.
  CarAhead car_ahead(const Leader & lead) const;
  /// Speed command of the l-psi law behind `lead` (thesis eq 5.40-5.42).
  double platoon_speed(const Leader & lead) const;
  double stop_law(double stop_s, double dt_s) const;
  /// The laws' target speed for this step (commits to or gives back crossroad passes).
  double speed_law(double now_s, double dt_s, const std::optional<Leader> & lead);
  /// A new local plan from the current state (MDL free, or CDL fixed t_g while early).
  void replan(double now_s, double v_target);
  /// DL-Tiji (or plain Tiji while splitting is blocked) on a local problem; counts it.
  tiji::DlResult solve(const tiji::LocalProblem & local);
  /// MDL goal distance along the corridor for this plan.
  double free_horizon_m(double v_target) const;
  /// Integrates the car over one step under the plan's steering and min(plan, law) a.
  void drive(double now_s, double dt_s, double v_target);
  /// Body centre of the car in the map frame.
  core::Vec2 body_centre() const;
  /// Itinerary arc length of the itinerary point nearest the corridor point at arc length cs
  /// (non-decreasing; nearly constant where the corridor leaves the polygon, on a U-turn loop).
  double itinerary_s_of(double corridor_s_m) const;
  /// Its inverse: the corridor arc length where the corridor reaches itinerary arc length s.
  double corridor_s_of(double s_m) const;
  /// `gives_way_to`, if given, is set to the car we give way to when that is why not;
  /// `refusal`, if given, says why not (its crossroad fields are the caller's).
  bool may_enter(const Pass & pass, double now_s, const std::optional<Leader> & lead,
                 std::optional<std::uint32_t> * gives_way_to = nullptr,
                 EntryRefusal * refusal = nullptr);
  /// `open` and the passes after it whose stop points the car could no longer stop before
  /// once committed to `open` at its speed now, and the one after `open` if its stop point is
  /// less than a car length past `open`'s entry along the corridor: decided together.
  std::vector<Pass *> decided_with(Pass & open, double dt_s);
  /// The guards of the stretches where the corridor takes the body out of its lane.
  std::vector<LaneExitGuard> make_lane_exit_guards() const;
  /// A guard of our way into a crossroad: the body from its stop point until it is out of the
  /// region (uncontrolled_in_way_in).
  LaneExitGuard make_way_in_guard(const map::Itinerary::CrossroadPass & where) const;
  /// The uncontrolled car in or coming into our way into `pass` (its guard), if any, but for
  /// one that has stood with us kStandoffS or more (others_inside_or_coming says why).
  std::optional<std::uint32_t> uncontrolled_in_way_in(const Pass & pass, double now_s,
                                                      const std::optional<Leader> & lead);
  /// Sets the guard's bounding circle from its sweep.
  static void bound_sweep(LaneExitGuard & guard);
  /// Our speed bound over the guard's stretch (its curvature), for a car length past its end.
  double stretch_speed_mps(const LaneExitGuard & guard) const;
  /// A lane exit of a car on a lane beside ours: its sweep, and the sweep's middle.
  struct BesideExit
  {
    core::Vec2 middle;
    std::vector<kinematics::PlacedFootprint> sweep;
  };
  using BesideExits = std::map<std::uint32_t, std::vector<BesideExit>>;
  /// The lane exits a car makes on lane `e` by every trip through it (nominal: rear axle on
  /// its corridor's centreline).
  std::vector<BesideExit> exits_on_lane(std::uint32_t e, const kinematics::Footprint & body) const;
  /// Bodies of cars driving the lanes beside ours (tg adjacency) over their own lane exits
  /// near `exit`; `known` holds the lanes' exits found so far (exits_on_lane).
  std::vector<kinematics::PlacedFootprint> swept_beside(const tiji::LaneExit & exit,
                                                        const kinematics::Footprint & body,
                                                        BesideExits & known) const;
  /// Nobody (but the cars of our own lanes) is in the guard's sweep or will come into it while
  /// we are there; a standing car counts as coming only if it goes first (a dynamic obstacle
  /// before an agent, else the lower id), so two cars that wait for each other agree who goes.
  /// Returns the first car found in the way (an uncontrolled one only, if so asked), or
  /// nothing if clear.
  std::optional<std::uint32_t> lane_exit_blocker(const LaneExitGuard & guard, double now_s,
                                                 const std::optional<Leader> & lead,
                                                 bool uncontrolled_only = false);
  /// Body poses of `known` along its corridor (or straight on, if its route is unknown) from
  /// where it is now over reach_m, or until it turns into one of `our_lanes`.
  std::vector<kinematics::PlacedFootprint> predicted_bodies(const traffic::KnownVehicle & known,
                                                            double now_s, double reach_m,
                                                            const std::set<std::uint32_t> & our_lanes);
  /// Where the front bumper stops for a pass's crossroad without a slot: the map's stop line,
  /// and at least stop_margin_m before the region entry [m of itinerary arc length].
  double stop_point_s(const map::Itinerary::CrossroadPass & where) const;
  /// Gives back the slot of a committed crossing the car can no longer meet before the region.
  void withdraw_missed_crossing(double now_s, double dt_s);
  /// Rear-axle corridor arc length of the car whose front bumper is at itinerary arc length s.
  double rear_cs_for_front(double s_front_m) const;
  /// SDL, once per step: sense, find the blockage ahead, start, watch and end a dodge.
  void sensor_layer_step(double now_s, const std::optional<Leader> & lead);
  /// Starts a dodge around block_ if there is room and (check_window) nobody is coming; false
  /// otherwise.
  bool try_dodge(double now_s, const std::optional<Leader> & lead, bool check_window);
  /// Nobody coming the other way (or dodging ahead of us) within range_m, and nobody crossing
  /// or turning close by: the escape may borrow the opposite lane.
  bool dodge_window_clear(double range_m) const;
  /// Makes `trajectory` (starting now) the plan the car executes.
  void install_plan(kinematics::Trajectory trajectory, double now_s, bool success, bool fixed);
  /// How long car `id` and we have both stood still, by fresh news (0 if either moves).
  double stood_with_us_s(std::uint32_t id, double now_s) const;
  /// Car `id` set off lately (kStandoffSetOffS) after standing with us kStandoffYieldS or more.
  bool set_off_after_standing_with_us(std::uint32_t id, double now_s) const;
  /// The car inside the region, or coming, that we give way to at `pass`, if any.
  std::optional<std::uint32_t> others_inside_or_coming(const Pass & pass, double now_s,
                                                       double my_clear_s,
                                                       const std::optional<Leader> & lead) const;
  void release(Pass & pass, double now_s);

  const map::CityMap & city_;
  scenario::Trip trip_;
  OnboardParams params_;
  kinematics::CarParams car_params_;
  tiji::Params tiji_params_;
  map::Itinerary itinerary_;
  tiji::Setup setup_;
  tiji::DlSolver plain_solver_;  ///< the same Tiji without splits (split_max = 1)
  std::vector<double> itinerary_s_table_;  ///< itinerary_s_of() every kTableStepM of corridor
  std::vector<double> turn_speed_table_;  ///< turn_speed_mps() every kTableStepM of itinerary
  std::vector<LaneExitGuard> lane_exit_guards_;
  /// By the pass's region entry [m of itinerary]: its way-in guard (make_way_in_guard).
  std::map<double, LaneExitGuard> way_in_guards_;
  std::map<std::uint32_t, TheirItinerary> their_itineraries_;  ///< cache of predicted_bodies
  traffic::TrafficPicture picture_;
  traffic::OwnershipTable ownership_;
  std::vector<Pass> passes_;
  std::vector<std::uint32_t> spawn_after_;
  std::set<std::uint32_t> heard_;
  std::map<std::uint32_t, double> appeared_s_;  ///< when each car's state (re)appeared
  /// A car's stand still (below kStandingStillMps), by the stamps of its states.
  struct Stand
  {
    double since_s{0.0};
    double until_s{0.0};
  };
  std::map<std::uint32_t, double> standing_since_;  ///< stamp from which each car stands still
  std::map<std::uint32_t, double> kept_silent_;  ///< received_s of the silence each was kept over
  std::map<std::uint32_t, Stand> set_off_;  ///< the last stand of each car that set off lately
  std::optional<double> waiting_since_s_;  ///< since when we stand still (after departure)
  std::uint32_t last_leader_id_{wire::kNone};
  bool hold_departure_{false};
  std::optional<LateLeader> late_leader_;
  std::optional<HeldBy> held_by_;
  std::optional<EntryRefusal> entry_refusal_;
  std::optional<RefusedOrder> refused_order_;
  std::optional<Unheard> unheard_;
  std::vector<wire::Release> releases_;
  OnboardCounters counters_;
  Platooning platooning_;
  double s_start_{0.0};
  double s_goal_{0.0};
  double s_{0.0};
  double v_{0.0};
  double a_{0.0};
  kinematics::State car_;
  kinematics::Control control_;
  double cs_{0.0};
  double lateral_m_{0.0};  ///< rear axle from the corridor centreline, signed (left > 0)
  ActivePlan plan_;
  double next_plan_s_{-1e300};
  double split_blocked_until_cs_{-1e300};
  std::vector<float> plan_times_ms_;
  std::optional<SensorLayer> sdl_;
  std::optional<Blockage> block_;  ///< the blocked stretch ahead, from the last grid test
  bool dodging_{false};
  bool dodge_stalled_{false};  ///< dodging, but the rest of the escape is blocked: braking
  std::set<std::uint32_t> closed_lanes_;
  std::optional<routing::DStarLite> router_;  ///< made at the first replan (goal: the goal lane)
  std::uint32_t route_seq_{1};
  std::string cut_off_;
  double last_step_s_{0.0};
  double next_escape_s_{-1e300};
  double next_block_test_s_{-1e300};  ///< blocked tests between scans: at most one per scan period
  bool departed_{false};
  bool ended_{false};
  double departure_s_{0.0};
  double arrival_s_{0.0};
  std::uint64_t seq_{0};
};

}  // namespace coopnav::vehicle

#endif  // COOPNAV__VEHICLE__ONBOARD_HPP_
