#include "coopnav/middleware/topics.hpp"

#include <stdexcept>

namespace coopnav::mw
{

const std::vector<TopicSpec>& all_topics()
{
  using wire::MsgType;
  static const std::vector<TopicSpec> table = {
    {MsgType::VehicleState, "coopnav_vehicle_state", "vehicle_state", qos::periodic_state()},
    {MsgType::RouteAnnouncement, "coopnav_route", "route", qos::latched()},
    {MsgType::CoordinationOrder, "coopnav_coordination_order", "order", qos::coordination()},
    {MsgType::CoordinationAck, "coopnav_coordination_ack", "ack", qos::coordination()},
    {MsgType::SlotAssignment, "coopnav_slot_assignment", "slots", qos::latched()},
    {MsgType::Release, "coopnav_release", "release", qos::coordination()},
    {MsgType::PlatoonMessage, "coopnav_platoon", "platoon", qos::coordination()},
    {MsgType::CrossroadOwnership, "coopnav_crossroad_ownership", "ownership", [] {
       Qos q = qos::latched();
       // Owners beat every 0.5 s; a lapse beyond 2 s hands the crossroads to a standby.
       q.liveliness_lease_s = 2.0;
       return q;
     }()},
  };
  return table;
}

const TopicSpec& topic_spec(wire::MsgType type)
{
  for (const auto& t : all_topics()) {
    if (t.type == type) {
      return t;
    }
  }
  throw std::logic_error("no topic for wire type " + std::string(wire::type_name(type)));
}

const TopicSpec* find_topic(const std::string& short_name)
{
  for (const auto& t : all_topics()) {
    if (short_name == t.short_name) {
      return &t;
    }
  }
  return nullptr;
}

}  // namespace coopnav::mw
