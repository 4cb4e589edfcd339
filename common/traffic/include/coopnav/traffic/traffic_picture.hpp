#ifndef COOPNAV__TRAFFIC__TRAFFIC_PICTURE_HPP_
#define COOPNAV__TRAFFIC__TRAFFIC_PICTURE_HPP_

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "coopnav/wire/messages.hpp"

namespace coopnav::traffic
{

/// Latest knowledge of one vehicle. Wire convention: x, y and s of a VehicleState are the
/// centre of the vehicle's footprint (length_m x width_m), s along its announced itinerary.
struct KnownVehicle
{
  std::optional<wire::VehicleState> state;
  std::optional<wire::RouteAnnouncement> route;
  /// The version before `route`: a vehicle that replanned announces its new route and its
  /// state with the new version one after the other, and until both have arrived its state
  /// still matches this one (the two agree on the lanes up to the replan point).
  std::optional<wire::RouteAnnouncement> previous_route;
  double received_s{0.0};  ///< local simulation time the state arrived

  /// The route of the state's version (route or previous_route), nullptr if neither.
  const wire::RouteAnnouncement * route_of_state() const
  {
    if (!state) {
      return nullptr;
    }
    if (route && route->route_seq == state->route_seq) {
      return &*route;
    }
    if (previous_route && previous_route->route_seq == state->route_seq) {
      return &*previous_route;
    }
    return nullptr;
  }

  bool on_road() const { return state && state->state != wire::LayerState::STATE_END; }
  bool dynamic_obstacle() const
  {
    return state ? state->kind == wire::VehicleKind::KIND_DYNAMIC_OBSTACLE
                 : route && route->kind == wire::VehicleKind::KIND_DYNAMIC_OBSTACLE;
  }
  /// Arc length at time t assuming constant speed since the stamp.
  double s_at(double t_s) const;
};

/// Where a vehicle stands relative to one crossroad it passes.
struct Approach
{
  std::uint32_t vehicle_id{0};
  const wire::RouteStretch * stretch{nullptr};
  double front_to_entry_m{0.0};  ///< > 0 before the region, <= 0 once the front is in
  bool inside{false};            ///< some part of the body is in [s_entry, s_exit]
  double v_mps{0.0};
};

/// The car directly ahead of `a` on the same in-lane of the same crossroad (outside the
/// region), or nullptr: only the first car of a queue can reach the region next.
const Approach * car_ahead_in_lane(const Approach & a, const std::vector<Approach> & others);

/// True if nobody in `others` is ahead of `a` on its in-lane (car_ahead_in_lane is nullptr).
bool first_in_lane(const Approach & a, const std::vector<Approach> & others);

/// The picture a process keeps of the fleet. Stale or duplicated samples (seq not newer than
/// the one kept; routes with an older route_seq) are ignored, so delivery order does not matter.
class TrafficPicture
{
public:
  /// \return false if the sample was ignored (older seq than known, or own id).
  bool update(const wire::VehicleState & state, double now_s);
  bool update(const wire::RouteAnnouncement & route);
  /// Forgets the state of vehicles not heard for more than max_age_s (they are presumed gone
  /// from where they were; their route is kept for when they are heard again), except those
  /// `keep` (if given) still vouches for, and drops vehicles that ended.
  using KeepSilent = std::function<bool(std::uint32_t id, const KnownVehicle & v)>;
  void forget_stale(double now_s, double max_age_s, const KeepSilent & keep = {});

  const KnownVehicle * find(std::uint32_t id) const;
  const std::map<std::uint32_t, KnownVehicle> & vehicles() const { return vehicles_; }
  void set_self(std::uint32_t id) { self_ = id; }

  /// The vehicle's next (or current) pass of `crossroad` at time now_s, from its route and
  /// extrapolated state; nullopt when it does not pass there or has left it.
  std::optional<Approach> approach(const KnownVehicle & v, std::uint32_t crossroad,
                                   double now_s) const;
  /// Every vehicle on the road that is inside or approaching `crossroad` within range_m.
  std::vector<Approach> approaching(std::uint32_t crossroad, double range_m, double now_s) const;

private:
  std::map<std::uint32_t, KnownVehicle> vehicles_;
  std::uint32_t self_{wire::kNone};
};

}  // namespace coopnav::traffic

#endif  // COOPNAV__TRAFFIC__TRAFFIC_PICTURE_HPP_
