#include "coopnav/infrastructure/crossroad_owner.hpp"

#include <algorithm>

#include "coopnav/conflict/conflict.hpp"
#include "coopnav/priority/travel_time.hpp"

namespace coopnav::infrastructure
{
namespace
{
constexpr std::size_t kMaxSlotsPerMessage = 32;  // bound of Slot sequences in the IDL
// Crossing times are padded by this much: the car's own speed law may be a bit slower.
constexpr double kCrossingPadS = 0.3;
// The share of a_max with which the vehicles brake ahead of a turn (vehicle::OnboardParams::
// plan_brake_fraction): their approach to a turning region is modelled the same way here.
constexpr double kTurnBrakeFraction = 0.8;
// A vehicle this close to (or in) one of our crossroads whose states stopped this long ago
// (sim s) is reported as lost contact (run k11e's agent waited 200 s at a stop line of ours
// without an order). Within kContactRangeM of the entry it is in a tile we read (we hear every
// tile within locality.hearing_m, 150 m, of our crossroads); further out it may not be.
constexpr double kContactLostAfterS = 2.0;
constexpr double kContactRangeM = 100.0;
// Below this speed a car can stop within a few centimetres, and a committed car that slow
// before the region gives its slot back anyway (Onboard::withdraw_missed_crossing): its slot
// can be taken back without it being inside when it ends.
constexpr double kRevocableBelowMps = 1.0;
// Where a car's corridor cuts the corner before a region, its front has less run-up to the
// entry than its itinerary says (0.19 m against 0.95 m at Krems 81), and it enters slower
// than its fastest approach along the itinerary: a window sized from that approach left the
// car no moment at which its own check (in by t_exit) passed, and vehicle 29 of the 50-car
// Krems fleet (seed 2) stood at its first crossroad giving its slot back 115 times. Its
// crossing is sized from a run-up this much shorter.
constexpr double kRunUpShortfallM = 1.0;

double a_max_of(const traffic::KnownVehicle & v, double fallback)
{
  return v.route->a_max_mps2 > 0.0 ? v.route->a_max_mps2 : fallback;
}

// Inside a region no faster than the car's own turn bound there (0 = not announced).
double crossing_speed(const traffic::KnownVehicle & v, const wire::RouteStretch & stretch)
{
  const double v_max = v.route->v_max_mps;
  return stretch.v_limit_mps > 0.0 ? std::min(v_max, stretch.v_limit_mps) : v_max;
}
}  // namespace

CrossroadOwner::CrossroadOwner(std::uint32_t owner_id, std::vector<std::uint32_t> crossroads,
                               const OwnerParams & params)
: owner_id_(owner_id), crossroads_(crossroads.begin(), crossroads.end()), params_(params)
{
  for (const auto id : crossroads_) {
    state_[id];
  }
}

void CrossroadOwner::on_state(const wire::VehicleState & state, double now_s)
{
  if (!picture_.update(state, now_s)) {
    return;
  }
  const auto lost = lost_.find(state.vehicle_id);
  if (lost != lost_.end()) {
    Contact regained = lost->second;
    regained.regained_s = now_s;
    regained.s_m = state.s_m;
    contacts_.push_back(regained);
    lost_.erase(lost);
  }
}

void CrossroadOwner::on_route(const wire::RouteAnnouncement & route) { picture_.update(route); }

void CrossroadOwner::on_ack(const wire::CoordinationAck & ack, double now_s)
{
  if (ack.owner_id != owner_id_) {
    return;  // addressed to another owner (every owner hears every ack)
  }
  if (!owns(ack.crossroad_id)) {
    ++counters_.rejected;
    return;
  }
  auto & c = state_[ack.crossroad_id];
  const auto first = c.first_order_seq.find(ack.vehicle_id);
  if (!c.pending || ack.order_seq > c.pending->order_seq || first == c.first_order_seq.end() ||
      ack.order_seq < first->second ||
      std::find(c.pending->vehicles.begin(), c.pending->vehicles.end(), ack.vehicle_id) ==
        c.pending->vehicles.end()) {
    ++counters_.rejected;  // stale (an earlier approach), unknown or addressed to another round
    return;
  }
  if (ack.order_seq < c.pending->order_seq) {
    ++counters_.late_acks;
  }
  if (c.pending->acks.emplace(ack.vehicle_id, ack).second) {
    ++counters_.acks;
    if (c.pending->acks.size() == c.pending->vehicles.size()) {
      counters_.round_trips_s.push_back(now_s - c.pending->sent_s);
      counters_.round_trip_last_ack_from.push_back(ack.vehicle_id);
    }
  }
}

void CrossroadOwner::on_release(const wire::Release & release)
{
  if (release.owner_id != owner_id_) {
    return;  // addressed to another owner (every owner hears every release)
  }
  if (!owns(release.crossroad_id)) {
    ++counters_.rejected;
    return;
  }
  auto & c = state_[release.crossroad_id];
  const auto it = c.granted.find(release.vehicle_id);
  // The vehicle quotes the order_seq of the slot table it holds, which is never older than
  // the round that granted its slot; an older one is from a slot it had before (stale).
  if (it == c.granted.end() || release.order_seq < it->second.order_seq) {
    return;  // already released or expired (a duplicate), or stale
  }
  c.granted.erase(it);
  c.changed = true;
  ++counters_.releases;
}

void CrossroadOwner::watch_contacts(double now_s)
{
  for (auto it = lost_.begin(); it != lost_.end();) {
    it = picture_.find(it->first) == nullptr ? lost_.erase(it) : std::next(it);  // forgotten
  }
  // Before forget_stale drops the state: afterwards "where was it" is gone.
  for (const auto & [id, v] : picture_.vehicles()) {
    if (!v.on_road() || now_s - v.received_s <= kContactLostAfterS || lost_.count(id) != 0) {
      continue;
    }
    const auto * route = v.route_of_state();
    if (route == nullptr) {
      continue;
    }
    for (const auto & st : route->stretches) {
      if (owns(st.crossroad_id) && st.s_exit_m > v.state->s_m &&
          st.s_entry_m - v.state->s_m < kContactRangeM) {
        const Contact c{id, st.crossroad_id, st.s_entry_m, v.received_s, -1.0, v.state->s_m};
        lost_[id] = c;
        ++counters_.contacts_lost;
        contacts_.push_back(c);
        break;
      }
    }
  }
}

std::vector<CrossroadOwner::Contact> CrossroadOwner::take_contacts()
{
  std::vector<Contact> out;
  out.swap(contacts_);
  return out;
}

CrossroadOwner::Outbox CrossroadOwner::step(double now_s)
{
  Outbox out;
  watch_contacts(now_s);
  picture_.forget_stale(now_s, 5.0 * params_.state_max_age_s);
  for (auto & [id, c] : state_) {
    for (auto it = c.granted.begin(); it != c.granted.end();) {
      const auto * v = picture_.find(it->first);
      const bool gone = v && v->state && !picture_.approach(*v, id, now_s);
      if (it->second.slot.t_exit_s + params_.slot_grace_s < now_s || gone) {
        counters_.expired += gone ? 0 : 1;
        it = c.granted.erase(it);
        c.changed = true;
      } else {
        ++it;
      }
    }
    revoke_slots_before_the_car_ahead(id, c, now_s);
    for (auto it = c.first_order_seq.begin(); it != c.first_order_seq.end();) {
      const auto * v = picture_.find(it->first);
      it = (v && picture_.approach(*v, id, now_s)) ? std::next(it) : c.first_order_seq.erase(it);
    }
    if (c.pending) {
      const bool complete = c.pending->acks.size() == c.pending->vehicles.size();
      if (complete || now_s >= c.pending->deadline_s) {
        counters_.ack_timeouts += c.pending->vehicles.size() - c.pending->acks.size();
        decide(id, c, now_s);
        c.pending.reset();
        c.changed = true;
      }
    } else {
      std::vector<traffic::Approach> waiting;
      for (const auto & a : picture_.approaching(id, params_.approach_distance_m, now_s)) {
        const auto * v = picture_.find(a.vehicle_id);
        if (a.inside || v->dynamic_obstacle() || c.granted.count(a.vehicle_id) != 0) {
          continue;
        }
        if (decided_before(*v, a)) {
          continue;  // its slot here comes with the one before (joined_from)
        }
        const double a_max = a_max_of(*v, params_.default_a_max_mps2);
        const double arrive_s =
          priority::fastest_travel(a.front_to_entry_m, a.v_mps, v->route->v_max_mps, a_max).time_s;
        if (arrive_s <= params_.order_horizon_s) {
          waiting.push_back(a);
        }
      }
      if (!waiting.empty()) {
        std::sort(waiting.begin(), waiting.end(), [](const auto & a, const auto & b) {
          return a.front_to_entry_m < b.front_to_entry_m;
        });
        Pending p;
        p.order_seq = ++order_seq_;
        p.sent_s = now_s;
        p.deadline_s = now_s + params_.ack_timeout_s;
        for (const auto & a : waiting) {
          if (p.vehicles.size() < kMaxSlotsPerMessage) {
            p.vehicles.push_back(a.vehicle_id);
            c.first_order_seq.emplace(a.vehicle_id, p.order_seq);
          }
        }
        wire::CoordinationOrder order;
        order.crossroad_id = id;
        order.owner_id = owner_id_;
        order.order_seq = p.order_seq;
        order.stamp_s = now_s;
        order.ack_deadline_s = p.deadline_s;
        order.vehicles = p.vehicles;
        out.orders.push_back(order);
        ++counters_.orders;
        c.pending = std::move(p);
      }
    }
    if (c.changed || (!c.granted.empty() && now_s - c.last_published_s >= params_.republish_s)) {
      out.slots.push_back(assignment(id, c, now_s));
      c.last_published_s = now_s;
      c.changed = false;
    }
  }
  return out;
}

void CrossroadOwner::revoke_slots_before_the_car_ahead(std::uint32_t id, Crossroad & c, double now_s)
{
  if (c.granted.size() < 2) {
    return;
  }
  // A slot that comes before the slot of the agent ahead in the same in-lane cannot be used:
  // the car stands behind that agent. It arises when the one ahead gave its slot back and was
  // ordered again, after the slots already granted (N = 100 on Krems, crossroads 34 and 35: two
  // queues, each follower first, each leader last, nobody moved for minutes). Only a car that
  // stands or creeps is revoked: it can stop, and it is not committed. It is ordered again,
  // now behind its leader.
  const auto here = picture_.approaching(id, params_.approach_distance_m, now_s);
  for (const auto & a : here) {
    const auto mine = c.granted.find(a.vehicle_id);
    if (a.inside || a.v_mps >= kRevocableBelowMps || mine == c.granted.end()) {
      continue;
    }
    const traffic::Approach * ahead = traffic::car_ahead_in_lane(a, here);
    const auto theirs = ahead ? c.granted.find(ahead->vehicle_id) : c.granted.end();
    if (theirs != c.granted.end() && theirs->second.slot.t_entry_s > mine->second.slot.t_entry_s) {
      c.granted.erase(mine);
      c.changed = true;
      ++counters_.revoked;
    }
  }
}

std::vector<const wire::RouteStretch *> CrossroadOwner::joined_from(
  const traffic::KnownVehicle & v, const traffic::Approach & a) const
{
  std::vector<const wire::RouteStretch *> joined{a.stretch};
  const auto & stretches = v.route_of_state()->stretches;
  for (auto i = static_cast<std::size_t>(a.stretch - stretches.data()) + 1; i < stretches.size(); ++i) {
    const wire::RouteStretch & next = stretches[i];
    if (!owns(next.crossroad_id) || next.s_entry_m - joined.back()->s_exit_m >= params_.joint_gap_m) {
      break;
    }
    joined.push_back(&next);
  }
  return joined;
}

bool CrossroadOwner::decided_before(const traffic::KnownVehicle & v, const traffic::Approach & a) const
{
  const auto & stretches = v.route_of_state()->stretches;
  const auto i = static_cast<std::size_t>(a.stretch - stretches.data());
  if (v.dynamic_obstacle() || i == 0) {
    return false;
  }
  const wire::RouteStretch & before = stretches[i - 1];
  const double front_s = a.stretch->s_entry_m - a.front_to_entry_m;
  return owns(before.crossroad_id) && a.stretch->s_entry_m - before.s_exit_m < params_.joint_gap_m &&
         front_s < before.s_entry_m;
}

std::vector<priority::Interval> CrossroadOwner::taken(std::uint32_t id,
                                                      const std::vector<traffic::Approach> & here,
                                                      double now_s, std::uint32_t except) const
{
  const Crossroad & c = state_.at(id);
  std::vector<priority::Interval> busy;
  for (const auto & [vid, g] : c.granted) {
    if (vid != except) {
      busy.push_back({g.slot.t_entry_s, g.slot.t_exit_s});
    }
  }
  for (const auto & a : here) {
    if (!a.inside || a.vehicle_id == except || c.granted.count(a.vehicle_id) != 0) {
      continue;
    }
    // Somebody in the region without a slot of ours: it is there until it is through.
    const auto & v = *picture_.find(a.vehicle_id);
    const double v_cross = crossing_speed(v, *a.stretch);
    const double left = a.stretch->s_exit_m - a.stretch->s_entry_m + v.state->length_m + a.front_to_entry_m;
    busy.push_back({now_s, now_s + priority::fastest_travel(std::max(0.0, left), std::min(a.v_mps, v_cross),
                                                            v_cross, a_max_of(v, params_.default_a_max_mps2))
                                       .time_s +
                             kCrossingPadS});
  }
  return busy;
}

void CrossroadOwner::decide(std::uint32_t id, Crossroad & c, double now_s)
{
  auto here = picture_.approaching(id, params_.approach_distance_m, now_s);
  const std::vector<priority::Interval> busy = taken(id, here, now_s, wire::kNone);
  std::vector<priority::Candidate> candidates;
  std::map<std::uint32_t, std::vector<const wire::RouteStretch *>> regions;  // per vehicle
  // Nearest to the region first, so that a queue's leader is a candidate before its followers.
  std::stable_sort(here.begin(), here.end(), [](const auto & x, const auto & y) {
    return x.front_to_entry_m < y.front_to_entry_m;
  });
  std::map<std::uint32_t, std::size_t> candidate_of;  // vehicle id -> index in candidates
  for (const auto & a : here) {
    if (a.inside) {
      continue;  // in `busy` unless it holds a slot
    }
    const auto & v = *picture_.find(a.vehicle_id);
    if (decided_before(v, a)) {
      continue;  // its slot here comes with the one before (joined_from)
    }
    const double v_max = v.route->v_max_mps;
    const double a_max = a_max_of(v, params_.default_a_max_mps2);
    const bool dynamic = v.dynamic_obstacle();
    const bool acked = c.pending->acks.count(a.vehicle_id) != 0;
    // An agent that did not ACK is treated as a dynamic obstacle (thesis §5.4.1): its
    // free window is reserved, though the no-slot-no-entry rule will stop it at the line.
    const bool uncontrolled = dynamic || (!acked && c.granted.count(a.vehicle_id) == 0);
    if (!uncontrolled && !acked) {
      continue;  // holds a slot already
    }
    const traffic::Approach * ahead = traffic::car_ahead_in_lane(a, here);
    if (uncontrolled && ahead != nullptr) {
      continue;  // queued behind another car: it cannot come before that one
    }
    // An agent's window covers the regions it cannot wait between (an obstacle does not
    // wait anyway: its window here is what it takes here).
    std::vector<const wire::RouteStretch *> joined =
      uncontrolled ? std::vector<const wire::RouteStretch *>{a.stretch} : joined_from(v, a);
    double v_cross = v_max;
    for (const auto * st : joined) {
      v_cross = std::min(v_cross, crossing_speed(v, *st));
    }
    const double through = joined.back()->s_exit_m - a.stretch->s_entry_m + v.state->length_m;
    // Earliest arrival, no faster than the car's turn bound at the entry: the vehicles' speed
    // laws brake to it before the region at kTurnBrakeFraction of a_max.
    const double v_entry = crossing_speed(v, *a.stretch);
    const auto arrive = priority::fastest_travel(a.front_to_entry_m, a.v_mps, v_max, a_max,
                                                 v_entry, kTurnBrakeFraction * a_max);
    priority::Candidate cand;
    cand.id = a.vehicle_id;
    cand.dynamic_obstacle = uncontrolled;
    cand.t_free_s = now_s + arrive.time_s;
    // The entry speed from a run-up kRunUpShortfallM shorter than the itinerary's.
    const auto run_up = priority::fastest_travel(std::max(0.0, a.front_to_entry_m - kRunUpShortfallM),
                                                 a.v_mps, v_max, a_max, v_entry, kTurnBrakeFraction * a_max);
    cand.cross_free_s = priority::fastest_travel(through, std::min(run_up.end_speed_mps, v_cross),
                                                 v_cross, a_max).time_s +
                        kCrossingPadS;
    cand.cross_from_rest_s = priority::fastest_travel(through, 0.0, v_cross, a_max).time_s + kCrossingPadS;
    cand.rest_s = std::max(0.0, v.route->length_m - joined.back()->s_exit_m) / v_max;
    for (std::size_t k = 1; k < joined.size(); ++k) {
      const std::uint32_t next = joined[k]->crossroad_id;
      const auto also = taken(next, picture_.approaching(next, params_.approach_distance_m, now_s),
                              now_s, a.vehicle_id);
      cand.busy_also.insert(cand.busy_also.end(), also.begin(), also.end());
    }
    // An agent queued behind another car enters after it, whatever its own distance says: a
    // car that departed between a slot holder and the region would otherwise wait for the
    // holder's slot while the holder waits behind it (seen at N = 100 on Krems).
    if (ahead != nullptr) {
      const auto leader = candidate_of.find(ahead->vehicle_id);
      const auto granted = c.granted.find(ahead->vehicle_id);
      if (leader != candidate_of.end()) {
        const priority::Candidate & l = candidates[leader->second];
        cand.t_free_s = std::max(cand.t_free_s, l.t_free_s + l.cross_free_s + params_.priority.gap_s);
        if (!l.dynamic_obstacle) {
          cand.behind_id = l.id;
        }
      } else if (granted != c.granted.end()) {
        cand.t_free_s = std::max(cand.t_free_s, granted->second.slot.t_exit_s + params_.priority.gap_s);
      } else {
        continue;  // its leader is not ordered now: neither is it
      }
    }
    candidate_of[a.vehicle_id] = candidates.size();
    candidates.push_back(std::move(cand));
    regions[a.vehicle_id] = std::move(joined);
  }
  const priority::Decision d = priority::choose_crossing_order(candidates, busy, params_.priority);
  ++counters_.decisions;
  // The alarm: somebody's earliest window [t_free, t_free + crossing] meets another's.
  std::vector<conflict::TimeWindow> windows;
  for (const auto & b : busy) {
    windows.push_back({b.begin_s, b.end_s});
  }
  for (const auto & cand : candidates) {
    windows.push_back({cand.t_free_s, cand.t_free_s + cand.cross_free_s});
  }
  bool alarm = false;
  for (std::size_t i = 0; i < windows.size() && !alarm; ++i) {
    for (std::size_t j = i + 1; j < windows.size() && !alarm; ++j) {
      alarm = conflict::windows_overlap(windows[i], windows[j], params_.priority.gap_s);
    }
  }
  if (alarm) {
    ++counters_.conflicts;
  }
  counters_.orders_evaluated += d.orders_evaluated;
  for (const auto & plan : d.slots) {
    if (plan.dynamic_obstacle) {
      continue;
    }
    // One window at every region decided together: the car's front reaches none of them
    // before it opens, and is through all of them when it ends.
    for (const auto * st : regions[plan.id]) {
      wire::Slot slot;
      slot.vehicle_id = plan.id;
      slot.rank = plan.rank;
      slot.t_entry_s = plan.t_entry_s;
      slot.t_exit_s = plan.t_exit_s;
      slot.x1_m = st->s_entry_m;
      slot.x2_m = st->s_exit_m;
      slot.v_entry_mps = 0.0;
      slot.dynamic_obstacle = false;
      Crossroad & at = st->crossroad_id == id ? c : state_.at(st->crossroad_id);
      at.granted[plan.id] = {slot, c.pending->order_seq};
      at.first_order_seq.erase(plan.id);
      at.changed = true;
      ++counters_.slots;
    }
  }
}

wire::SlotAssignment CrossroadOwner::assignment(std::uint32_t id, const Crossroad & c,
                                                double now_s) const
{
  wire::SlotAssignment a;
  a.crossroad_id = id;
  a.owner_id = owner_id_;
  a.order_seq = order_seq_;
  a.stamp_s = now_s;
  for (const auto & [vid, g] : c.granted) {
    if (a.slots.size() < kMaxSlotsPerMessage) {
      a.slots.push_back(g.slot);
    }
  }
  std::sort(a.slots.begin(), a.slots.end(),
            [](const wire::Slot & x, const wire::Slot & y) { return x.t_entry_s < y.t_entry_s; });
  for (std::size_t i = 0; i < a.slots.size(); ++i) {
    a.slots[i].rank = static_cast<std::uint32_t>(i);
  }
  return a;
}

wire::CrossroadOwnership CrossroadOwner::heartbeat(double now_s, double lease_s)
{
  wire::CrossroadOwnership h;
  h.owner_id = owner_id_;
  h.seq = ++heartbeat_seq_;
  h.stamp_s = now_s;
  h.lease_s = lease_s;
  h.crossroads.assign(crossroads_.begin(), crossroads_.end());
  for (const auto & [id, v] : picture_.vehicles()) {  // ascending by id
    if (v.on_road() && now_s - v.received_s <= kContactLostAfterS && v.route_of_state() != nullptr) {
      h.heard.push_back(id);
    }
  }
  return h;
}

}  // namespace coopnav::infrastructure
