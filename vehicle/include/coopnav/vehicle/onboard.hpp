#ifndef COOPNAV__VEHICLE__ONBOARD_HPP_
#define COOPNAV__VEHICLE__ONBOARD_HPP_

#include <cstdint>
#include <optional>
#include <set>
#include <vector>

#include "coopnav/map/city_map.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/traffic/traffic_picture.hpp"
#include "coopnav/vehicle/platooning.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::vehicle
{

struct OnboardParams
{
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
};

/// What the onboard stack did, for the vehicle's result file and the run summary.
struct OnboardCounters
{
  int orders{0};            ///< coordination orders addressed to this vehicle
  int acks{0};
  int slots{0};             ///< crossing slots received
  int slots_given_up{0};    ///< slots not met and handed back
  int crossings{0};         ///< crossroads crossed with a slot
  /// Crossroads where it was coordinated with others (the thesis's "crossroad coordination":
  /// an order naming several vehicles, or a slot table with another slot within
  /// kConflictWindowS of ours). A crossing alone still needs a slot but is not counted.
  int crossroad_coordinations{0};
  int crossroads_ordered{0};       ///< crossroads where any order reached it
  double coordination_time_s{0.0}; ///< total time in Coordination-crossing at counted crossroads
  double coordination_max_s{0.0};  ///< longest single crossroad coordination (order -> release)
  double stopped_time_s{0.0};      ///< time at standstill after departure
  int platoon_coordinations{0};    ///< platoons joined as a follower (accepted joins)
  int platoon_merges{0};           ///< joins that brought our own followers along
  double platoon_time_s{0.0};      ///< total time as a platoon follower
};

/// The onboard platform of one vehicle, without the middleware: the process feeds it the
/// messages it received and publishes what it returns. Its own car is simulated here.
///
/// Skeleton behaviour (W1): the car moves along its itinerary under a bounded longitudinal
/// law (speed limited by the curvature ahead, by the car ahead and by stop lines; behind a
/// platoon leader also by the l-psi law, which never overrides the car-following bound); it may
/// enter a crossroad only inside a slot from the crossroad's owner (agents) or when the
/// crossroad is free of others and nobody with an earlier arrival is coming (dynamic
/// obstacles). Without a slot an agent stops before the stop line: a lost or late message
/// costs time, never a crossing.
class Onboard
{
public:
  Onboard(const map::CityMap & city, const scenario::Trip & trip, const OnboardParams & params);

  /// Vehicles that start on our lane before us: we spawn only after we heard each on the road.
  void set_spawn_predecessors(std::vector<std::uint32_t> ids) { spawn_after_ = std::move(ids); }

  void on_state(const wire::VehicleState & state, double now_s);
  void on_route(const wire::RouteAnnouncement & route);
  /// \return the ACK to send (agents only, once per order).
  std::optional<wire::CoordinationAck> on_order(const wire::CoordinationOrder & order,
                                                double now_s);
  void on_slots(const wire::SlotAssignment & slots, double now_s);
  void on_platoon(const wire::PlatoonMessage & msg, double now_s);

  /// Advances the car from now_s by dt_s.
  void step(double now_s, double dt_s);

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

  const OnboardCounters & counters() const { return counters_; }
  const Platooning & platooning() const { return platooning_; }
  const map::Itinerary & itinerary() const { return itinerary_; }
  double departure_s() const { return departure_s_; }
  double arrival_s() const { return arrival_s_; }
  /// Trip time alone on the road at top speed (the delay reference of the study).
  double free_flow_s() const;
  double s_m() const { return s_; }
  double v_mps() const { return v_; }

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
    bool coordinated{false};  ///< an order reached us for this pass
    bool conflict{false};     ///< others were coordinated with us here
    double order_s{0.0};      ///< when the first order for this pass arrived
    bool committed{false};    ///< front past the point of no stopping, or in the region
    bool done{false};         ///< rear past the region
    double v_limit_mps{0.0};  ///< our speed bound through the region (turn curvature)
  };

  double front() const { return s_ + 0.5 * params_.length_m; }
  double rear() const { return s_ - 0.5 * params_.length_m; }
  Pass * next_pass();
  bool spawn_clear() const;
  /// The nearest vehicle ahead in our lane: arc length of its rear on our itinerary and its
  /// speed; nullopt if nobody is ahead within follow_range_m.
  struct Leader
  {
    double rear_s{0.0};
    double v_mps{0.0};
    std::uint32_t id{0};
  };
  std::optional<Leader> leader() const;
  /// Speed bound of the lateral-acceleration limit at arc length s (infinite on a straight).
  double turn_speed_mps(double s_m) const;
  /// Time until the rear is out of the pass's region at best (full acceleration, but no
  /// faster than the turn allows inside it).
  double clear_time_s(const Pass & pass) const;
  /// Pilot surveillance's view of the leader: kind, platoon and whether its route goes on
  /// where ours does.
  CarAhead car_ahead(const Leader & lead) const;
  /// Speed command of the l-psi law behind `lead` (thesis eq 5.40-5.42).
  double platoon_speed(const Leader & lead) const;
  double stop_law(double stop_s, double dt_s) const;
  bool may_enter(const Pass & pass, double now_s, const std::optional<Leader> & lead) const;
  bool others_inside_or_coming(const Pass & pass, double now_s, double my_clear_s,
                               const std::optional<Leader> & lead) const;
  void release(Pass & pass, double now_s);

  const map::CityMap & city_;
  scenario::Trip trip_;
  OnboardParams params_;
  map::Itinerary itinerary_;
  traffic::TrafficPicture picture_;
  std::vector<Pass> passes_;
  std::vector<std::uint32_t> spawn_after_;
  std::set<std::uint32_t> heard_;
  std::vector<wire::Release> releases_;
  OnboardCounters counters_;
  Platooning platooning_;
  double s_start_{0.0};
  double s_goal_{0.0};
  double s_{0.0};
  double v_{0.0};
  double a_{0.0};
  bool departed_{false};
  bool ended_{false};
  double departure_s_{0.0};
  double arrival_s_{0.0};
  std::uint64_t seq_{0};
};

}  // namespace coopnav::vehicle

#endif  // COOPNAV__VEHICLE__ONBOARD_HPP_
