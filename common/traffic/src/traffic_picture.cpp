#include "coopnav/traffic/traffic_picture.hpp"

#include <algorithm>
#include <iterator>

namespace coopnav::traffic
{

const Approach * car_ahead_in_lane(const Approach & a, const std::vector<Approach> & others)
{
  const Approach * ahead = nullptr;
  for (const auto & o : others) {
    if (o.vehicle_id != a.vehicle_id && !o.inside && o.stretch && a.stretch &&
        o.stretch->crossroad_id == a.stretch->crossroad_id &&
        o.stretch->in_edge == a.stretch->in_edge && o.front_to_entry_m < a.front_to_entry_m &&
        (ahead == nullptr || o.front_to_entry_m > ahead->front_to_entry_m)) {
      ahead = &o;
    }
  }
  return ahead;
}

bool first_in_lane(const Approach & a, const std::vector<Approach> & others)
{
  return car_ahead_in_lane(a, others) == nullptr;
}

double KnownVehicle::s_at(double t_s) const
{
  if (!state) {
    return 0.0;
  }
  return state->s_m + state->v_mps * std::max(0.0, t_s - state->stamp_s);
}

bool TrafficPicture::update(const wire::VehicleState & state, double now_s)
{
  if (state.vehicle_id == self_) {
    return false;
  }
  KnownVehicle & known = vehicles_[state.vehicle_id];
  if (known.state && state.seq <= known.state->seq) {
    return false;
  }
  known.state = state;
  known.received_s = now_s;
  return true;
}

bool TrafficPicture::update(const wire::RouteAnnouncement & route)
{
  if (route.vehicle_id == self_) {
    return false;
  }
  KnownVehicle & known = vehicles_[route.vehicle_id];
  if (known.route && route.route_seq < known.route->route_seq) {
    return false;
  }
  if (known.route && route.route_seq > known.route->route_seq) {
    known.previous_route = std::move(known.route);
  }
  known.route = route;
  return true;
}

void TrafficPicture::forget_stale(double now_s, double max_age_s, const KeepSilent & keep)
{
  for (auto it = vehicles_.begin(); it != vehicles_.end();) {
    KnownVehicle & v = it->second;
    const bool ended = v.state && v.state->state == wire::LayerState::STATE_END;
    // A silent vehicle loses its state but keeps its route: routes are latched and arrive
    // once, so a vehicle heard again (back in our tiles) must still be known with its route.
    if (v.state && now_s - v.received_s > max_age_s && !(keep && keep(it->first, v))) {
      v.state.reset();
    }
    it = ended || (!v.state && !v.route) ? vehicles_.erase(it) : std::next(it);
  }
}

const KnownVehicle * TrafficPicture::find(std::uint32_t id) const
{
  const auto it = vehicles_.find(id);
  return it == vehicles_.end() ? nullptr : &it->second;
}

std::optional<Approach> TrafficPicture::approach(const KnownVehicle & v, std::uint32_t crossroad,
                                                 double now_s) const
{
  const wire::RouteAnnouncement * route = v.route_of_state();
  if (!v.on_road() || route == nullptr) {
    return std::nullopt;
  }
  const double s = v.s_at(now_s);
  const double half = 0.5 * v.state->length_m;
  for (const auto & stretch : route->stretches) {
    if (stretch.crossroad_id != crossroad || s - half > stretch.s_exit_m) {
      continue;
    }
    Approach a;
    a.vehicle_id = v.state->vehicle_id;
    a.stretch = &stretch;
    a.front_to_entry_m = stretch.s_entry_m - (s + half);
    a.inside = a.front_to_entry_m <= 0.0;
    a.v_mps = v.state->v_mps;
    return a;
  }
  return std::nullopt;
}

std::vector<Approach> TrafficPicture::approaching(std::uint32_t crossroad, double range_m,
                                                  double now_s) const
{
  std::vector<Approach> out;
  for (const auto & [id, v] : vehicles_) {
    auto a = approach(v, crossroad, now_s);
    if (a && a->front_to_entry_m <= range_m) {
      out.push_back(*a);
    }
  }
  return out;
}

}  // namespace coopnav::traffic
