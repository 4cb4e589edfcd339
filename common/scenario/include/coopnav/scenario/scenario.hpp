#ifndef COOPNAV__SCENARIO__SCENARIO_HPP_
#define COOPNAV__SCENARIO__SCENARIO_HPP_

#include <cstdint>
#include <stdexcept>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/map/city_map.hpp"
#include "coopnav/map/route.hpp"

namespace coopnav::scenario
{

/// Thrown when the requested fleet cannot be placed on the map (message says why).
struct ScenarioError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/// What the fleet looks like (keys fleet.* of the configuration).
struct ScenarioParams
{
  int vehicles{20};
  double dynamic_ratio{0.25};     ///< share of vehicles that are uncontrolled (rounded)
  std::uint64_t seed{1};
  double start_spacing_s{0.1};    ///< departure i leaves at first_departure_s + i * spacing
  double first_departure_s{0.0};
  double min_route_m{150.0};      ///< shorter trips are redrawn (a trip should meet traffic)
  double max_route_m{0.0};        ///< longer trips are redrawn (soft: see make_trips); 0 = none
  double v_max_mps{10.0};         ///< agents' speed bound
  /// Dynamic obstacles drive at their own speed, drawn in [fraction, 1] * v_max.
  double dynamic_speed_fraction{0.7};
  /// Pinned routes (key fleet.trips): entry i is vehicle i's route as TG node ids, driven
  /// exactly (start lane nodes[0] -> nodes[1], ..., goal lane ending at nodes.back()). Kind,
  /// departure and speed are drawn as usual, and every vehicle without a pin gets the trip
  /// it would have without any pin (the draws are made and then replaced).
  std::vector<std::vector<std::uint32_t>> pinned_routes;
};

/// One vehicle's trip: a route from the start of one lane to the end of another.
struct Trip
{
  std::uint32_t vehicle_id{0};
  bool dynamic_obstacle{false};
  std::uint32_t start_edge{map::kInvalidId};  ///< first lane (TG edge); spawn at its start
  std::uint32_t goal_edge{map::kInvalidId};   ///< last lane; the trip ends at its end
  map::Route route;                           ///< start_edge.from ... goal_edge.to
  double depart_s{0.0};                       ///< simulation time of departure
  double v_max_mps{10.0};                     ///< this vehicle's own speed bound
};

/// The trips of the whole fleet, index = vehicle id. Deterministic for (map, params): every
/// process computes the same list. Start lanes are all different while there are at least
/// as many lanes as vehicles; routes U-turn or make a turn loop (has_turn_loop) at a
/// crossroad, or turn round in a short dead end (has_short_dead_end_turn), only where no start
/// lane tried leads elsewhere (at a dead end they must turn round).
/// Route lengths are kept in [min_route_m, max_route_m] where a draw allows it; a start lane
/// from which every route drawn is longer than max_route_m, or U-turns or loops, gives way
/// to the next lanes of the cycle (up to 8), and the best route of those is kept.
/// Pinned routes replace the drawn ones of their vehicles (see ScenarioParams::pinned_routes).
/// \throws ScenarioError, for a pinned route naming its entry as `fleet.trips[i] (a-b-c)`:
/// more pins than vehicles, fewer than 3 nodes, an unknown node, two nodes no lane joins.
std::vector<Trip> make_trips(const map::CityMap & city, const ScenarioParams & params);

/// How far before the end of `lane` a trip ending there stops the front of a car of
/// `car_length_m` [m]: 0 where the lane ends in a street; where it ends at a crossroad, its stop
/// line (the lane's end is inside the sweeps of the cars crossing there, which do not know the
/// trip ends before it; Krems 139, N = 100 seed 5); where it ends at a dead end, its turn-round
/// setback (clear of the loop of a car turning round there; Krems 374, N = 100 seed 6). Nothing
/// where that is capped or the car does not fit on the lane before it (the trip then ends at
/// the lane's end: Onboard::goal_s).
std::optional<double> goal_setback_m(const map::CityMap & city, std::uint32_t lane, double car_length_m);

/// True if a trip of the city's car (StopLineParams::car_length_m) can end on `lane` before
/// its stop line, or its turn-round setback at a dead end (goal_setback_m). Drawn trips end
/// only on such lanes.
bool has_room_to_stop(const map::CityMap & city, std::uint32_t lane);

/// True if `route` turns by more than 120 degrees at a crossroad (between the directions of
/// its lanes over their last and first 8 m): the vehicles' corridor makes such a turn a loop
/// wider than the junction, whose sweep reaches over where other lanes' cars wait. Drawn
/// trips take such a route only where their start lane allows no other (as U-turns).
bool has_turn_loop(const map::CityMap & city, const map::Route & route);

/// True if `route` turns round at a dead end where a car waiting at the stop line of the lane
/// back out (before the crossroad at the stub's mouth) is not yet back on that lane: the
/// car's U-turn is a forward-only loop (tiji::CorridorOptions::u_turn_radius_m, 4.7 m for the
/// fleet's car) that puts it back on its lane only some 10-20 m into the way out
/// (map::LaneCrossroadLimits::turn_round_rejoin_m), and a car waiting inside its loop stands
/// across the lane in, where cars turn into the stub. Measured on Krems: a 15.4 m stub, car
/// centre 1.6 m off its lane at the stop line (docs/PERFORMANCE.md "A U-turn in a short dead
/// end"), and a 30.7 m one (dead end 404, N = 100 seed 10), 1.3 m from the lane in's centre;
/// both collided with a car turning in. Until session 29 a stub shorter than 25 m stood for
/// this. Drawn trips take such a route only where their start lane allows no other.
bool has_short_dead_end_turn(const map::CityMap & city, const map::Route & route);

/// Reads a pinned route "3-4-5" (TG node ids joined by '-', no spaces) into its node ids.
/// \throws ScenarioError saying what is wrong with the text (not naming any key).
std::vector<std::uint32_t> parse_node_path(const std::string & text);

/// Crossroads joined by a lane shorter than this [m] are owned by one process. A car cannot
/// wait between two such regions (it is 4.5 m long, and its stop line for the second lies
/// inside the first), so it needs both slots at once (`vehicle::Onboard` decides them
/// together). From two owners they came on their own rounds, each slot lapsed while the car
/// waited for the other, and it stood for minutes (Krems 288/87, 3.3 m apart, and 34/35,
/// 1.6 m, at N = 100: docs/PERFORMANCE.md, session 24). One owner freed 288/87, and since it
/// decides a car's pass of both in one round with one window (infrastructure::CrossroadOwner,
/// OwnerParams::joint_gap_m) 34/35 too.
constexpr double kJointOwnershipLaneM = 10.0;

/// For every TG node, the smallest crossroad id of its ownership group: the crossroads joined
/// to it, directly or through others, by lanes shorter than kJointOwnershipLaneM (itself when
/// there is none; dead ends are their own).
std::vector<std::uint32_t> ownership_groups(const map::CityMap & city);

/// The infrastructure process (0 .. owners-1) that owns `crossroad`: its ownership group's
/// smallest id modulo `owners`, a fixed partition that everybody derives from the map, so an
/// order from anyone else is recognisably foreign. Derives every group on each call: for many
/// crossroads, ownership_groups() once.
std::uint32_t crossroad_owner(const map::CityMap & city, std::uint32_t crossroad, int owners);

/// The crossroads (TG nodes of kind Crossroad) owned by `owner` out of `owners`.
std::vector<std::uint32_t> owned_crossroads(const map::CityMap & city, std::uint32_t owner,
                                            int owners);

}  // namespace coopnav::scenario

#endif  // COOPNAV__SCENARIO__SCENARIO_HPP_
