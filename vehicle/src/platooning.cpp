#include "coopnav/vehicle/platooning.hpp"

namespace coopnav::vehicle
{

Platooning::Platooning(std::uint32_t self_id, bool agent, PlatoonParams params)
: self_(self_id), agent_(agent), params_(params)
{
}

std::uint32_t Platooning::platoon_id() const
{
  if (following()) {
    return joined_platoon_;
  }
  return followers_.empty() ? wire::kNone : self_;
}

double Platooning::time_following_s(double now_s) const
{
  return time_following_s_ + (following() ? now_s - joined_s_ : 0.0);
}

wire::PlatoonMessage Platooning::message(wire::PlatoonEvent event, std::uint32_t target,
                                         double now_s)
{
  wire::PlatoonMessage m;
  m.sender_id = self_;
  m.seq = ++seq_;
  m.stamp_s = now_s;
  m.event = event;
  m.platoon_id = platoon_id();
  m.leader_id = leader_id_;
  m.target_id = target;
  m.desired_gap_m = 0.0;
  for (const std::uint32_t f : followers_) {
    if (m.members.size() < 64) {
      m.members.push_back(f);
    }
  }
  return m;
}

void Platooning::leave(double now_s)
{
  outgoing_.push_back(message(wire::PlatoonEvent::PLATOON_LEAVE, leader_id_, now_s));
  time_following_s_ += now_s - joined_s_;
  leader_id_ = wire::kNone;
  joined_platoon_ = wire::kNone;
}

void Platooning::update(const std::optional<CarAhead> & ahead, double now_s)
{
  if (!agent_ || ended_) {
    return;
  }
  const bool eligible = ahead && ahead->agent && ahead->same_next_lane;
  if (following()) {
    if (!eligible || ahead->id != leader_id_ || ahead->gap_m > params_.leave_gap_m) {
      leave(now_s);
    } else if (ahead->platoon_id != wire::kNone && ahead->platoon_id != joined_platoon_) {
      joined_platoon_ = ahead->platoon_id;  // our leader joined another platoon: merged
    }
    return;
  }
  // Never behind a car of our own platoon: a follower of ours that got ahead (the cars were
  // seen swapped, or one overtook on a dodge) would close a cycle, each following the other.
  const bool ours = eligible && (followers_.count(ahead->id) != 0 ||
                                 (ahead->platoon_id != wire::kNone && ahead->platoon_id == self_));
  if (eligible && !ours && ahead->gap_m < params_.join_gap_m &&
      (requested_ != ahead->id || now_s - requested_s_ >= params_.retry_s)) {
    requested_ = ahead->id;
    requested_s_ = now_s;
    outgoing_.push_back(message(wire::PlatoonEvent::PLATOON_JOIN_REQUEST, ahead->id, now_s));
  }
}

void Platooning::on_message(const wire::PlatoonMessage & msg, double now_s)
{
  if (!agent_ || msg.sender_id == self_) {
    return;
  }
  switch (msg.event) {
    case wire::PlatoonEvent::PLATOON_JOIN_REQUEST:
      // Not from the car we follow, nor from the one we have just asked to follow: a cycle.
      if (msg.target_id == self_ && !ended_ && msg.sender_id != leader_id_ &&
          !(msg.sender_id == requested_ && now_s - requested_s_ < params_.retry_s)) {
        followers_.insert(msg.sender_id);
        outgoing_.push_back(message(wire::PlatoonEvent::PLATOON_JOIN_ACCEPT, msg.sender_id, now_s));
      }
      break;
    case wire::PlatoonEvent::PLATOON_JOIN_ACCEPT:
      // Only the answer to our latest request counts: a late accept from a car that is no
      // longer ahead of us must not make it our leader.
      if (msg.target_id == self_ && !following() && msg.sender_id == requested_ && !ended_) {
        leader_id_ = msg.sender_id;
        joined_platoon_ = msg.platoon_id != wire::kNone ? msg.platoon_id : msg.sender_id;
        joined_s_ = now_s;
        requested_ = wire::kNone;
        ++joins_;
        if (!followers_.empty()) {
          ++merges_;
          outgoing_.push_back(message(wire::PlatoonEvent::PLATOON_MERGE, wire::kNone, now_s));
        }
      } else if (msg.target_id == self_ && msg.sender_id != leader_id_) {
        // Unwanted (late) accept: tell the sender we are not its follower.
        outgoing_.push_back(message(wire::PlatoonEvent::PLATOON_LEAVE, msg.sender_id, now_s));
      }
      break;
    case wire::PlatoonEvent::PLATOON_LEAVE:
      followers_.erase(msg.sender_id);
      break;
    case wire::PlatoonEvent::PLATOON_MERGE:
    case wire::PlatoonEvent::PLATOON_STATUS:
      break;  // followers learn the platoon id from their leader's state
  }
}

void Platooning::end(double now_s)
{
  if (ended_) {
    return;
  }
  if (following()) {
    leave(now_s);
  }
  ended_ = true;
  followers_.clear();
}

std::vector<wire::PlatoonMessage> Platooning::take_outgoing()
{
  std::vector<wire::PlatoonMessage> out;
  out.swap(outgoing_);
  return out;
}

}  // namespace coopnav::vehicle
