#ifndef COOPNAV__INFRASTRUCTURE__CROSSROAD_OWNER_HPP_
#define COOPNAV__INFRASTRUCTURE__CROSSROAD_OWNER_HPP_

#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "coopnav/priority/crossing_order.hpp"
#include "coopnav/traffic/traffic_picture.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::infrastructure
{

struct OwnerParams
{
  double approach_distance_m{45.0};  ///< the owner watches this far before each entry
  /// An agent gets its order once it could reach the entry within this time at full
  /// acceleration: at v_max = 10 m/s, a_max = 2 m/s^2 that is 2.5 s before its non-return
  /// point (nrp = x1 - v^2 / 2 a_max, 25 m before the entry), leaving the ACK round and the
  /// decision time before the car must brake for want of a slot (approach_distance_m binds
  /// first at top speed; the horizon holds back slow and stopped cars further out).
  double order_horizon_s{6.0};
  double ack_timeout_s{0.5};
  double republish_s{1.0};
  double slot_grace_s{2.0};          ///< an unreleased slot is dropped this long after its exit
  double state_max_age_s{1.0};
  double default_a_max_mps2{2.0};
  /// Crossroads of ours this close along a car's itinerary (one region's exit to the next
  /// one's entry, [m]) are decided for it as one region, in the round of the first: it cannot
  /// wait between them (scenario::kJointOwnershipLaneM gives such crossroads one owner).
  double joint_gap_m{10.0};
  priority::Params priority;
};

struct OwnerCounters
{
  std::uint64_t orders{0};            ///< coordination orders sent
  std::uint64_t acks{0};              ///< valid ACKs received
  std::uint64_t ack_timeouts{0};      ///< vehicles that did not ACK in time
  std::uint64_t rejected{0};          ///< ACKs/releases addressed to us for crossroads or rounds not ours
  std::uint64_t late_acks{0};         ///< ACKs of an earlier round of the same approach, accepted
  std::uint64_t decisions{0};         ///< priority evaluations
  /// Alarms: decisions where the arrival windows of two vehicles in play (or one and a granted
  /// slot, or one and a vehicle inside) overlap, widened by the priority gap.
  std::uint64_t conflicts{0};
  std::uint64_t orders_evaluated{0};  ///< permutations evaluated, summed
  std::uint64_t slots{0};             ///< agent slots granted
  std::uint64_t releases{0};
  std::uint64_t expired{0};           ///< slots dropped without a Release
  /// Slots taken back from a standing car because the agent ahead of it in its lane holds a
  /// later one (CrossroadOwner::step).
  std::uint64_t revoked{0};
  std::vector<double> round_trips_s;  ///< order sent -> last ACK, per complete round
  /// The vehicle whose ACK completed each round of round_trips_s (the slow end of it).
  std::vector<std::uint32_t> round_trip_last_ack_from;
  /// Vehicles near or in one of our crossroads whose states stopped (see Contact).
  std::uint64_t contacts_lost{0};
};

/// The external platform for the crossroads one infrastructure process owns (thesis §5.4),
/// without the middleware. Per crossroad it watches the approaching vehicles, sends an order
/// to the agents that near it without a slot, collects their ACKs, evaluates the crossing
/// order over all k! permutations (dynamic obstacles first) and publishes the slots. Every
/// slot granted stays valid until released or expired, with one exception: the slot of a car
/// that stands or creeps behind an agent in its lane whose slot comes later is taken back
/// (it could not be used; the car can stop). Later slots are placed around the granted ones,
/// so a vehicle never sees its slot moved. A car's pass of crossroads of ours that follow each
/// other closer than joint_gap_m is decided as one region, in the round of the first: one
/// window, clear at each of them, granted at each.
class CrossroadOwner
{
public:
  CrossroadOwner(std::uint32_t owner_id, std::vector<std::uint32_t> crossroads,
                 const OwnerParams & params);

  void on_state(const wire::VehicleState & state, double now_s);
  void on_route(const wire::RouteAnnouncement & route);
  void on_ack(const wire::CoordinationAck & ack, double now_s);
  void on_release(const wire::Release & release);

  struct Outbox
  {
    std::vector<wire::CoordinationOrder> orders;
    std::vector<wire::SlotAssignment> slots;
  };
  Outbox step(double now_s);
  /// The crossroads we own, and the vehicles we hear now (fresh state and its route): a car
  /// near one of ours that is not listed knows it cannot be ordered, and renews its writers.
  wire::CrossroadOwnership heartbeat(double now_s, double lease_s);

  const OwnerCounters & counters() const { return counters_; }
  /// Contact with a vehicle within 100 m of one of our crossroads, or in it, lost (its states
  /// stopped for 2 s) or regained. Without its states it gets no order: the log says so, and
  /// for how long.
  struct Contact
  {
    std::uint32_t vehicle_id{0};
    std::uint32_t crossroad_id{0};  ///< the first of ours it had still to pass
    double entry_s_m{0.0};          ///< where that crossroad's region starts on its itinerary
    double last_heard_s{0.0};
    double regained_s{-1.0};        ///< < 0: lost now
    double s_m{0.0};                ///< its arc length when last (or again) heard
  };
  std::vector<Contact> take_contacts();
  bool owns(std::uint32_t crossroad) const { return crossroads_.count(crossroad) != 0; }
  /// Takes a crossroad over at run time (a standby, when its owner fell silent). Its table is
  /// rebuilt from what this owner has heard: the approaching vehicles' states and routes;
  /// slots the previous owner granted are unknown here, and the vehicles stop using them
  /// (their owner's lease lapsed), so every car not yet inside is ordered afresh.
  void adopt(std::uint32_t crossroad)
  {
    crossroads_.insert(crossroad);
    state_[crossroad];
  }
  /// Gives a crossroad up (a higher owner id claims it too, or our claim lapsed while this
  /// process stood still): we order and grant nothing there any more and forget its orders
  /// and slots; adopt() would start it afresh.
  void give_up(std::uint32_t crossroad)
  {
    crossroads_.erase(crossroad);
    state_.erase(crossroad);
  }
  const std::set<std::uint32_t> & crossroads() const { return crossroads_; }

private:
  struct Granted
  {
    wire::Slot slot;
    std::uint64_t order_seq{0};
  };
  struct Pending
  {
    std::uint64_t order_seq{0};
    double sent_s{0.0};
    double deadline_s{0.0};
    std::vector<std::uint32_t> vehicles;
    std::map<std::uint32_t, wire::CoordinationAck> acks;
  };
  struct Crossroad
  {
    std::map<std::uint32_t, Granted> granted;  ///< by vehicle id
    std::optional<Pending> pending;
    /// First order of the current approach that named each waiting vehicle: an ACK to any
    /// order since then still shows the vehicle is coordinating (a late ACK of a timed-out
    /// round must not restart the exchange forever when round trips exceed the timeout).
    std::map<std::uint32_t, std::uint64_t> first_order_seq;
    double last_published_s{-1e300};
    bool changed{false};
  };

  void decide(std::uint32_t id, Crossroad & c, double now_s);
  /// The stretch of `a` and those of ours after it on its itinerary, each less than
  /// joint_gap_m past the one before: the regions decided with it.
  std::vector<const wire::RouteStretch *> joined_from(const traffic::KnownVehicle & v,
                                                      const traffic::Approach & a) const;
  /// True for an agent whose pass of the crossroad is decided with the one of ours just
  /// before it, whose region it has not entered yet (see joined_from).
  bool decided_before(const traffic::KnownVehicle & v, const traffic::Approach & a) const;
  /// When crossroad `id` is taken: its slots but `except`'s, and the vehicles in it without one
  /// (`here` is who approaches it) until they are through.
  std::vector<priority::Interval> taken(std::uint32_t id, const std::vector<traffic::Approach> & here,
                                        double now_s, std::uint32_t except) const;
  void revoke_slots_before_the_car_ahead(std::uint32_t id, Crossroad & c, double now_s);
  void watch_contacts(double now_s);
  wire::SlotAssignment assignment(std::uint32_t id, const Crossroad & c, double now_s) const;

  std::uint32_t owner_id_;
  std::set<std::uint32_t> crossroads_;
  OwnerParams params_;
  traffic::TrafficPicture picture_;
  std::map<std::uint32_t, Crossroad> state_;
  std::uint64_t order_seq_{0};
  std::uint64_t heartbeat_seq_{0};
  OwnerCounters counters_;
  std::map<std::uint32_t, Contact> lost_;  ///< by vehicle id, as reported lost
  std::vector<Contact> contacts_;
};

}  // namespace coopnav::infrastructure

#endif  // COOPNAV__INFRASTRUCTURE__CROSSROAD_OWNER_HPP_
