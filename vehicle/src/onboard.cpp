#include "coopnav/vehicle/onboard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "coopnav/core/angles.hpp"
#include "coopnav/platoon/l_psi.hpp"
#include "coopnav/priority/travel_time.hpp"

namespace coopnav::vehicle
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
// A car whose projection onto our itinerary is within this of it, heading within this
// angle of ours, is in our lane; crossing and oncoming traffic is the crossroad's business.
constexpr double kSameLaneLateralM = 2.0;
constexpr double kSameLaneHeadingRad = 0.9;
// A vehicle not heard from for this long is no longer assumed to be in a crossroad box.
constexpr double kBoxMemoryS = 5.0;
// Vehicles are forgotten only after their END, or after this long without a state (a car
// that fell silent stays an obstacle where it was last seen until then).
constexpr double kForgetAfterS = 30.0;
// Two slots at one crossroad closer than this in time mean the vehicles were coordinated.
constexpr double kConflictWindowS = 10.0;
}  // namespace

Onboard::Onboard(const map::CityMap & city, const scenario::Trip & trip,
                 const OnboardParams & params)
: city_(city),
  trip_(trip),
  params_(params),
  itinerary_(city, trip.route),
  platooning_(trip.vehicle_id, !trip.dynamic_obstacle, params.platoon)
{
  picture_.set_self(trip.vehicle_id);
  const auto & lanes = itinerary_.lanes();
  const double first_lane_start = lanes.empty() ? 0.0 : lanes.front().begin_s_m;
  const double last_lane_end = lanes.empty() ? itinerary_.length_m() : lanes.back().end_s_m;
  s_start_ = std::min(first_lane_start + 0.5 * params_.length_m + 0.5, itinerary_.length_m());
  s_goal_ = std::max(s_start_, last_lane_end - 0.5 * params_.length_m);
  s_ = s_start_;
  for (const auto & c : itinerary_.crossroads()) {
    if (city_.tg().node(c.node).is_crossroad()) {
      Pass pass{c, std::nullopt, 0, wire::kNone, false, false, false};
      // The same curvature bound as the speed law in step(), over the whole body's passage.
      pass.v_limit_mps = trip_.v_max_mps;
      for (double s = c.entry_s_m; s <= c.exit_s_m + params_.length_m; s += 0.5) {
        pass.v_limit_mps = std::min(pass.v_limit_mps, turn_speed_mps(s));
      }
      passes_.push_back(pass);
    }
  }
}

double Onboard::turn_speed_mps(double s_m) const
{
  const double kappa = std::abs(itinerary_.curvature(s_m));
  return kappa > 1e-6 ? std::sqrt(params_.lateral_accel_mps2 / kappa)
                      : std::numeric_limits<double>::infinity();
}

double Onboard::clear_time_s(const Pass & pass) const
{
  const double to_entry = std::max(0.0, pass.where.entry_s_m - front());
  const double through = std::min(pass.where.exit_s_m + params_.length_m - front(),
                                  pass.where.exit_s_m - pass.where.entry_s_m + params_.length_m);
  const auto arrive = priority::fastest_travel(to_entry, v_, trip_.v_max_mps, params_.a_max_mps2);
  return arrive.time_s + priority::fastest_travel(std::max(0.0, through),
                                                  std::min(arrive.end_speed_mps, pass.v_limit_mps),
                                                  pass.v_limit_mps, params_.a_max_mps2)
                           .time_s;
}

double Onboard::free_flow_s() const
{
  return priority::fastest_travel(s_goal_ - s_start_, 0.0, trip_.v_max_mps, params_.a_max_mps2)
    .time_s;
}

void Onboard::on_state(const wire::VehicleState & state, double now_s)
{
  heard_.insert(state.vehicle_id);
  picture_.update(state, now_s);
}

void Onboard::on_route(const wire::RouteAnnouncement & route) { picture_.update(route); }

std::optional<wire::CoordinationAck> Onboard::on_order(const wire::CoordinationOrder & order,
                                                       double now_s)
{
  if (trip_.dynamic_obstacle || ended_ ||
      std::find(order.vehicles.begin(), order.vehicles.end(), trip_.vehicle_id) ==
        order.vehicles.end()) {
    return std::nullopt;
  }
  for (auto & pass : passes_) {
    if (pass.where.node != order.crossroad_id || pass.done) {
      continue;
    }
    // Orders are per owner and strictly increasing: an older or repeated one is stale.
    if (pass.order_owner == order.owner_id && order.order_seq <= pass.last_order_seq) {
      return std::nullopt;
    }
    pass.order_owner = order.owner_id;
    pass.last_order_seq = order.order_seq;
    if (!pass.coordinated) {
      pass.coordinated = true;
      pass.order_s = now_s;
      ++counters_.crossroads_ordered;
    }
    pass.conflict = pass.conflict || order.vehicles.size() > 1;
    ++counters_.orders;
    ++counters_.acks;
    wire::CoordinationAck ack;
    ack.vehicle_id = trip_.vehicle_id;
    ack.crossroad_id = order.crossroad_id;
    ack.owner_id = order.owner_id;
    ack.order_seq = order.order_seq;
    ack.stamp_s = now_s;
    ack.accepted = true;
    ack.s_m = s_;
    ack.v_mps = v_;
    return ack;
  }
  return std::nullopt;
}

void Onboard::on_slots(const wire::SlotAssignment & slots, double /*now_s*/)
{
  if (trip_.dynamic_obstacle) {
    return;
  }
  for (auto & pass : passes_) {
    if (pass.where.node != slots.crossroad_id || pass.done || pass.committed) {
      continue;
    }
    std::optional<Slot> mine;
    for (const auto & slot : slots.slots) {
      if (slot.vehicle_id == trip_.vehicle_id && !slot.dynamic_obstacle) {
        mine = Slot{slots.owner_id, slots.order_seq, slot.t_entry_s, slot.t_exit_s};
      }
    }
    for (const auto & slot : slots.slots) {
      if (mine && slot.vehicle_id != trip_.vehicle_id &&
          std::abs(slot.t_entry_s - mine->t_entry_s) < kConflictWindowS) {
        pass.conflict = true;
      }
    }
    if (mine && (!pass.slot || pass.slot->t_entry_s != mine->t_entry_s)) {
      ++counters_.slots;
    }
    pass.slot = mine;
    return;
  }
}

Onboard::Pass * Onboard::next_pass()
{
  for (auto & pass : passes_) {
    if (!pass.done) {
      return &pass;
    }
  }
  return nullptr;
}

bool Onboard::spawn_clear() const
{
  for (const auto id : spawn_after_) {
    if (heard_.count(id) == 0) {
      return false;  // it has not left the spawn point yet (or we have not heard it)
    }
  }
  const core::Vec2 spawn = itinerary_.position(s_start_);
  for (const auto & [id, v] : picture_.vehicles()) {
    if (!v.on_road()) {
      continue;
    }
    const core::Vec2 p{v.state->x_m, v.state->y_m};
    if ((p - spawn).norm() < params_.spawn_clear_m) {
      return false;
    }
  }
  return true;
}

std::optional<Onboard::Leader> Onboard::leader() const
{
  std::optional<Leader> best;
  const core::Vec2 me = itinerary_.position(s_);
  for (const auto & [id, v] : picture_.vehicles()) {
    if (!v.on_road()) {
      continue;
    }
    // The last reported position, not extrapolated: the car ahead is never assumed further
    // on than it said, however old the news (its braking distance is credited instead).
    const auto & st = *v.state;
    const core::Vec2 p{st.x_m, st.y_m};
    if ((p - me).norm() > params_.follow_range_m + st.length_m) {
      continue;
    }
    const double s_other = itinerary_.project(p);
    if (s_other <= s_) {
      continue;
    }
    const double lateral = (itinerary_.position(s_other) - p).norm();
    const double dheading =
      std::abs(core::wrap_angle(itinerary_.heading_rad(s_other) - st.theta_rad));
    if (lateral > kSameLaneLateralM || dheading > kSameLaneHeadingRad) {
      continue;
    }
    // Ignore a projection that jumps ahead along a loop of our own itinerary.
    if (s_other - s_ > params_.follow_range_m + st.length_m) {
      continue;
    }
    const double rear_s = s_other - 0.5 * st.length_m;
    if (!best || rear_s < best->rear_s) {
      best = Leader{rear_s, st.v_mps, id};
    }
  }
  return best;
}

double Onboard::stop_law(double stop_s, double dt_s) const
{
  // Largest speed from which a planned braking stops the front at stop_s, keeping the
  // distance covered before the next control step in reserve.
  const double room = stop_s - front() - v_ * dt_s;
  if (room <= 0.0) {
    return 0.0;
  }
  return std::sqrt(2.0 * params_.plan_brake_fraction * params_.a_max_mps2 * room);
}

bool Onboard::others_inside_or_coming(const Pass & pass, double now_s, double my_clear_s,
                                      const std::optional<Leader> & lead) const
{
  const double my_arrive_s = priority::fastest_travel(std::max(0.0, pass.where.entry_s_m - front()),
                                                      v_, trip_.v_max_mps, params_.a_max_mps2)
                               .time_s;
  // Everybody at this crossroad, ourselves included, to tell who leads each queue.
  std::vector<traffic::Approach> here;
  for (const auto & [id, v] : picture_.vehicles()) {
    if (now_s - v.received_s <= kBoxMemoryS) {
      if (auto a = picture_.approach(v, pass.where.node, now_s)) {
        here.push_back(*a);
      }
    }
  }
  wire::RouteStretch mine{pass.where.node, pass.where.in_edge, pass.where.out_edge,
                          pass.where.entry_s_m, pass.where.exit_s_m};
  traffic::Approach self;
  self.vehicle_id = trip_.vehicle_id;
  self.stretch = &mine;
  self.front_to_entry_m = pass.where.entry_s_m - front();
  self.v_mps = v_;
  here.push_back(self);
  for (const auto & entry : here) {
    const traffic::Approach * a = &entry;
    if (a->vehicle_id == trip_.vehicle_id) {
      continue;
    }
    const std::uint32_t id = a->vehicle_id;
    const traffic::KnownVehicle & v = *picture_.find(id);
    if (a->inside) {
      // The car we follow through the crossroad is no conflict: we keep our gap to it.
      if (!(lead && lead->id == id)) {
        return true;
      }
      continue;
    }
    const double v_max = v.route ? v.route->v_max_mps : trip_.v_max_mps;
    const double a_max = v.route ? v.route->a_max_mps2 : params_.a_max_mps2;
    const double their_arrive_s =
      priority::fastest_travel(a->front_to_entry_m, a->v_mps, v_max, a_max).time_s;
    if (their_arrive_s > my_clear_s + 0.5 || !traffic::first_in_lane(*a, here)) {
      continue;  // they cannot reach the region before we are through
    }
    if (!trip_.dynamic_obstacle) {
      // Agents always give way to uncontrolled vehicles (thesis: dynamic obstacles first).
      if (v.dynamic_obstacle()) {
        return true;
      }
      continue;  // other agents: the owner's slots keep us apart
    }
    if (!v.dynamic_obstacle()) {
      // A dynamic obstacle does not run into an agent that can no longer stop before the
      // region. A waiting agent is no reason to wait: it gives way to us (no deadlock).
      const double stop_m = a->v_mps * a->v_mps / (2.0 * a_max) + 0.5 * a->v_mps + 2.0;
      if (v.state->crossroad_id == pass.where.node && a->v_mps > 0.5 &&
          a->front_to_entry_m <= stop_m) {
        return true;
      }
      continue;
    }
    // Between uncontrolled vehicles: first come, first served; near-ties go to the lower id,
    // so two that wait for each other always agree who goes.
    const bool near_tie = std::abs(their_arrive_s - my_arrive_s) < 0.5;
    if (near_tie ? id < trip_.vehicle_id : their_arrive_s < my_arrive_s) {
      return true;
    }
  }
  return false;
}

bool Onboard::may_enter(const Pass & pass, double now_s, const std::optional<Leader> & lead) const
{
  const double to_entry = std::max(0.0, pass.where.entry_s_m - front());
  const double clear_s = clear_time_s(pass);
  // Do not block the box: there must be room for the whole car beyond the exit.
  if (lead && lead->rear_s < pass.where.exit_s_m + params_.length_m + params_.min_gap_m &&
      lead->v_mps < 1.0) {
    return false;
  }
  if (trip_.dynamic_obstacle) {
    return !others_inside_or_coming(pass, now_s, clear_s, lead);
  }
  if (!pass.slot) {
    return false;
  }
  const Slot & slot = *pass.slot;
  const double arrive_s =
    priority::fastest_travel(to_entry, v_, trip_.v_max_mps, params_.a_max_mps2).time_s;
  // Even at full acceleration the front must not reach the region before the slot opens.
  if (now_s + arrive_s < slot.t_entry_s || now_s > slot.t_entry_s + params_.entry_slack_s) {
    return false;
  }
  if (now_s + clear_s > slot.t_exit_s) {
    return false;
  }
  return !others_inside_or_coming(pass, now_s, clear_s, lead);
}

void Onboard::release(Pass & pass, double now_s)
{
  if (!pass.slot) {
    return;
  }
  wire::Release r;
  r.vehicle_id = trip_.vehicle_id;
  r.crossroad_id = pass.where.node;
  r.owner_id = pass.slot->owner;
  r.order_seq = pass.slot->order_seq;
  r.stamp_s = now_s;
  releases_.push_back(r);
  pass.slot.reset();
}

void Onboard::step(double now_s, double dt_s)
{
  if (ended_) {
    return;
  }
  picture_.forget_stale(now_s, kForgetAfterS);
  if (!departed_) {
    if (now_s < trip_.depart_s || !spawn_clear()) {
      return;
    }
    departed_ = true;
    departure_s_ = now_s;
  }

  double v_target = trip_.v_max_mps;
  // Turns: the curvature over the braking distance ahead bounds the speed.
  const double look = v_ * v_ / (2.0 * params_.a_max_mps2) + 10.0;
  for (double ds = 0.0; ds <= look; ds += 2.0) {
    const double v_turn = turn_speed_mps(front() + ds);
    v_target = std::min(v_target, std::sqrt(v_turn * v_turn + 2.0 * params_.plan_brake_fraction *
                                                                params_.a_max_mps2 * ds));
  }
  const auto lead = leader();
  if (lead) {
    const double stop_s = lead->rear_s - params_.min_gap_m - params_.headway_s * v_ +
                          lead->v_mps * lead->v_mps / (2.0 * params_.a_max_mps2);
    v_target = std::min(v_target, stop_law(stop_s, dt_s));
  }
  platooning_.update(lead ? std::optional<CarAhead>(car_ahead(*lead)) : std::nullopt, now_s);
  if (lead && platooning_.following() && platooning_.leader_id() == lead->id) {
    v_target = std::min(v_target, platoon_speed(*lead));
  }
  Pass * pass = next_pass();
  if (pass && !pass->committed) {
    const double stop_s = pass->where.entry_s_m - params_.stop_margin_m;
    const double brake_m = v_ * v_ / (2.0 * params_.plan_brake_fraction * params_.a_max_mps2);
    const bool deciding = stop_s - front() <= brake_m + v_ * dt_s + 2.0;
    if (deciding && may_enter(*pass, now_s, lead)) {
      pass->committed = true;
      if (pass->slot) {
        ++counters_.crossings;
      }
    } else {
      v_target = std::min(v_target, stop_law(stop_s, dt_s));
      if (pass->slot && now_s > pass->slot->t_entry_s + params_.entry_slack_s) {
        ++counters_.slots_given_up;
        release(*pass, now_s);
      } else if (pass->slot && now_s < pass->slot->t_entry_s) {
        // Arrive at the entry no earlier than the slot opens.
        v_target = std::min(v_target, std::max(0.0, pass->where.entry_s_m - front()) /
                                        (pass->slot->t_entry_s - now_s) + 0.5);
      }
    }
  }

  a_ = std::clamp((v_target - v_) / dt_s, -params_.a_max_mps2, params_.a_max_mps2);
  const double v_next = std::clamp(v_ + a_ * dt_s, 0.0, trip_.v_max_mps);
  s_ += 0.5 * (v_ + v_next) * dt_s;
  v_ = v_next;
  if (v_ < 0.05) {
    counters_.stopped_time_s += dt_s;
  }
  for (auto & p : passes_) {
    if (!p.done && !p.committed && front() > p.where.entry_s_m) {
      // Only reachable through a stop law overrun; recorded so the region is released.
      p.committed = true;
    }
    if (!p.done && p.committed && rear() > p.where.exit_s_m) {
      p.done = true;
      release(p, now_s + dt_s);
      if (p.coordinated && p.conflict) {
        const double d = now_s + dt_s - p.order_s;
        ++counters_.crossroad_coordinations;
        counters_.coordination_time_s += d;
        counters_.coordination_max_s = std::max(counters_.coordination_max_s, d);
      }
    }
  }
  if (s_ >= s_goal_) {
    ended_ = true;
    arrival_s_ = now_s + dt_s;
    platooning_.end(arrival_s_);
  }
  counters_.platoon_coordinations = platooning_.joins();
  counters_.platoon_merges = platooning_.merges();
  counters_.platoon_time_s = platooning_.time_following_s(now_s + dt_s);
}

void Onboard::on_platoon(const wire::PlatoonMessage & msg, double now_s)
{
  platooning_.on_message(msg, now_s);
}

CarAhead Onboard::car_ahead(const Leader & lead) const
{
  CarAhead ahead;
  ahead.id = lead.id;
  ahead.gap_m = lead.rear_s - front();
  const traffic::KnownVehicle * known = picture_.find(lead.id);
  ahead.agent = known && !known->dynamic_obstacle();
  ahead.platoon_id = known && known->state ? known->state->platoon_id : wire::kNone;
  // Same path: the lane it is on is ours now or next, and its next lane is the one we take
  // after that (or we end on that lane).
  ahead.same_next_lane = false;
  if (known && known->state && known->route) {
    const auto & mine = itinerary_.lanes();
    const auto & theirs = known->route->edges;
    const std::uint32_t their_index = known->state->route_index;
    std::size_t i = 0;
    while (i + 1 < mine.size() && s_ > mine[i].end_s_m) {
      ++i;
    }
    for (std::size_t j = i; j < std::min(i + 2, mine.size()); ++j) {
      if (mine[j].tg_edge == known->state->tg_edge) {
        const std::uint32_t my_after = j + 1 < mine.size() ? mine[j + 1].tg_edge : wire::kNone;
        const std::uint32_t their_after =
          their_index + 1 < theirs.size() ? theirs[their_index + 1] : wire::kNone;
        ahead.same_next_lane = my_after == wire::kNone || my_after == their_after;
        break;
      }
    }
  }
  return ahead;
}

double Onboard::platoon_speed(const Leader & lead) const
{
  const traffic::KnownVehicle * known = picture_.find(lead.id);
  if (!known || !known->state) {
    return 0.0;
  }
  const auto & st = *known->state;
  const double s_lead = lead.rear_s + 0.5 * st.length_m;
  platoon::Motion leader{st.x_m, st.y_m, st.theta_rad, st.v_mps,
                         st.v_mps * itinerary_.curvature(s_lead)};
  const double heading = itinerary_.heading_rad(s_);
  const core::Vec2 rear_axle = itinerary_.position(s_) -
                               (0.5 * params_.length_m - params_.rear_axle_offset_m) *
                                 core::Vec2{std::cos(heading), std::sin(heading)};
  platoon::Motion me{rear_axle.x(), rear_axle.y(), heading, v_, v_ * itinerary_.curvature(s_)};
  // Desired bumper gap: the car-following law's own equilibrium spacing plus 1 m, so that the
  // platoon law tracks it smoothly and the car-following bound stays a backstop.
  const double a = params_.a_max_mps2;
  const double gap = params_.min_gap_m + params_.headway_s * v_ +
                     v_ * v_ / (2.0 * a) * (1.0 / params_.plan_brake_fraction - 1.0) + 1.0;
  platoon::Formation desired;
  desired.l_m = 0.5 * st.length_m + gap + params_.length_m - params_.rear_axle_offset_m -
                params_.platoon_d_m;
  platoon::Gains gains;
  gains.k_l = params_.platoon_k_l;
  gains.d_m = params_.platoon_d_m;
  const platoon::Command cmd = platoon::l_psi_control(leader, me, desired, gains);
  return std::clamp(cmd.v_mps, 0.0, trip_.v_max_mps);
}

wire::VehicleState Onboard::state_message(double now_s)
{
  wire::VehicleState st;
  st.vehicle_id = trip_.vehicle_id;
  st.seq = ++seq_;
  st.stamp_s = now_s;
  st.kind = trip_.dynamic_obstacle ? wire::VehicleKind::KIND_DYNAMIC_OBSTACLE
                                   : wire::VehicleKind::KIND_AGENT;
  st.state = wire::LayerState::STATE_FREE;
  st.crossroad_id = wire::kNone;
  if (platooning_.following()) {
    st.state = wire::LayerState::STATE_COORDINATION_PLATOONING;
  }
  for (const auto & p : passes_) {
    if (!p.done && p.coordinated) {
      st.state = wire::LayerState::STATE_COORDINATION_CROSSING;  // the crossroad decides first
    }
    if (!p.done && p.slot) {
      st.crossroad_id = p.where.node;
      break;
    }
  }
  if (ended_) {
    st.state = wire::LayerState::STATE_END;
  }
  const core::Vec2 p = itinerary_.position(s_);
  st.x_m = p.x();
  st.y_m = p.y();
  st.theta_rad = itinerary_.heading_rad(s_);
  st.phi_rad = 0.0;
  st.v_mps = v_;
  st.a_mps2 = a_;
  st.tg_edge = wire::kNone;
  st.route_index = 0;
  const auto & lanes = itinerary_.lanes();
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    if (s_ >= lanes[i].begin_s_m && s_ <= lanes[i].end_s_m) {
      st.tg_edge = lanes[i].tg_edge;
      st.route_index = static_cast<std::uint32_t>(i);
    }
  }
  st.s_m = s_;
  st.itinerary_length_m = itinerary_.length_m();
  st.route_seq = 1;
  st.platoon_id = platooning_.platoon_id();
  st.leader_id = platooning_.leader_id();
  st.length_m = params_.length_m;
  st.width_m = params_.width_m;
  return st;
}

wire::RouteAnnouncement Onboard::route_message(double now_s) const
{
  wire::RouteAnnouncement r;
  r.vehicle_id = trip_.vehicle_id;
  r.route_seq = 1;
  r.stamp_s = now_s;
  r.kind = trip_.dynamic_obstacle ? wire::VehicleKind::KIND_DYNAMIC_OBSTACLE
                                  : wire::VehicleKind::KIND_AGENT;
  r.start_node = trip_.route.nodes.front();
  r.goal_node = trip_.route.nodes.back();
  r.nodes = trip_.route.nodes;
  r.edges = trip_.route.edges;
  for (const auto & p : passes_) {
    r.stretches.push_back({p.where.node, p.where.in_edge, p.where.out_edge, p.where.entry_s_m,
                           p.where.exit_s_m, p.v_limit_mps});
  }
  r.length_m = itinerary_.length_m();
  r.v_max_mps = trip_.v_max_mps;
  r.a_max_mps2 = params_.a_max_mps2;
  r.vehicle_length_m = params_.length_m;
  // Model of the future: the free-flow profile from departure (accelerate, cruise).
  const double dist = s_goal_ - s_start_;
  for (int i = 0; i <= 8; ++i) {
    const double d = dist * i / 8.0;
    const auto t = priority::fastest_travel(d, 0.0, trip_.v_max_mps, params_.a_max_mps2);
    r.speed_profile.push_back({trip_.depart_s + t.time_s, s_start_ + d, t.end_speed_mps});
  }
  return r;
}

std::vector<wire::Release> Onboard::take_releases()
{
  std::vector<wire::Release> out;
  out.swap(releases_);
  return out;
}

}  // namespace coopnav::vehicle
