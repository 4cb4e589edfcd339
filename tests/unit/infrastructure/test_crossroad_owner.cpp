// CrossroadOwner without middleware: orders, ACKs, slot decisions, releases and expiry for
// hand-built vehicles approaching one owned crossroad.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "coopnav/infrastructure/crossroad_owner.hpp"
#include "coopnav/priority/travel_time.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::infrastructure::test
{
namespace
{

constexpr std::uint32_t kOwner = 0;
constexpr std::uint32_t kCrossroad = 5;
constexpr double kEntry = 100.0;
constexpr double kExit = 115.0;
constexpr double kLength = 4.0;
constexpr double kTol = 1e-9;

wire::RouteAnnouncement route(std::uint32_t id, std::uint32_t in_edge, bool dynamic = false,
                              std::uint32_t crossroad = kCrossroad)
{
  wire::RouteAnnouncement r;
  r.vehicle_id = id;
  r.route_seq = 1;
  r.kind = dynamic ? wire::VehicleKind::KIND_DYNAMIC_OBSTACLE : wire::VehicleKind::KIND_AGENT;
  r.stretches.push_back({crossroad, in_edge, in_edge + 100, kEntry, kExit});
  r.length_m = 300.0;
  r.v_max_mps = 10.0;
  r.a_max_mps2 = 2.0;
  r.vehicle_length_m = kLength;
  return r;
}

wire::VehicleState state(std::uint32_t id, std::uint64_t seq, double stamp, double s,
                         double v = 0.0, bool dynamic = false)
{
  wire::VehicleState st;
  st.vehicle_id = id;
  st.seq = seq;
  st.stamp_s = stamp;
  st.kind = dynamic ? wire::VehicleKind::KIND_DYNAMIC_OBSTACLE : wire::VehicleKind::KIND_AGENT;
  st.state = wire::LayerState::STATE_FREE;
  st.s_m = s;
  st.v_mps = v;
  st.route_seq = 1;
  st.crossroad_id = wire::kNone;
  st.length_m = kLength;
  st.width_m = 1.8;
  return st;
}

wire::CoordinationAck ack(std::uint32_t vehicle, std::uint64_t order_seq, double stamp,
                          std::uint32_t owner = kOwner, std::uint32_t crossroad = kCrossroad)
{
  wire::CoordinationAck a;
  a.vehicle_id = vehicle;
  a.crossroad_id = crossroad;
  a.owner_id = owner;
  a.order_seq = order_seq;
  a.stamp_s = stamp;
  a.accepted = true;
  return a;
}

wire::Release release(std::uint32_t vehicle, std::uint64_t order_seq,
                      std::uint32_t owner = kOwner)
{
  wire::Release r;
  r.vehicle_id = vehicle;
  r.crossroad_id = kCrossroad;
  r.owner_id = owner;
  r.order_seq = order_seq;
  return r;
}

const wire::Slot * slot_of(const wire::SlotAssignment & a, std::uint32_t vehicle)
{
  for (const auto & s : a.slots) {
    if (s.vehicle_id == vehicle) {
      return &s;
    }
  }
  return nullptr;
}

// One round for one vehicle at t: the order lists only it, it ACKs at once; the slot table.
wire::SlotAssignment ordered_alone(CrossroadOwner & owner, std::uint32_t vehicle, double t)
{
  auto out = owner.step(t);
  if (out.orders.size() != 1u || out.orders[0].vehicles != std::vector<std::uint32_t>{vehicle}) {
    ADD_FAILURE() << "expected one order for vehicle " << vehicle << " at t = " << t;
    return {};
  }
  owner.on_ack(ack(vehicle, out.orders[0].order_seq, t + 0.05), t + 0.05);
  out = owner.step(t + 0.1);
  if (out.slots.size() != 1u) {
    ADD_FAILURE() << "expected one slot table after vehicle " << vehicle << "'s ACK";
    return {};
  }
  return out.slots[0];
}

// One round for every vehicle the order at t lists (there must be one), each ACKing at once;
// the slot table.
wire::SlotAssignment ordered_together(CrossroadOwner & owner, double t)
{
  auto out = owner.step(t);
  if (out.orders.size() != 1u) {
    ADD_FAILURE() << "expected one order at t = " << t;
    return {};
  }
  for (const auto v : out.orders[0].vehicles) {
    owner.on_ack(ack(v, out.orders[0].order_seq, t + 0.05), t + 0.05);
  }
  out = owner.step(t + 0.1);
  if (out.slots.size() != 1u) {
    ADD_FAILURE() << "expected one slot table after the ACKs of t = " << t;
    return {};
  }
  return out.slots[0];
}

// Standing still, the earliest entry from d metres before it (d below the 25 m the car
// needs to reach 10 m/s at 2 m/s^2): d = a t^2 / 2.
double from_rest_s(double d) { return std::sqrt(2.0 * d / 2.0); }

// Two agents wait at crossroad 5, from in-lanes 10 and 11: 1 with its front 18 m before the
// entry (s = 80), 2 with 28 m to go (s = 70).
class OwnerTwoAgents : public ::testing::Test
{
protected:
  OwnerTwoAgents() : owner(kOwner, {kCrossroad}, params())
  {
    owner.on_route(route(1, 10));
    owner.on_route(route(2, 11));
    refresh(0.0);
  }

  static OwnerParams params()
  {
    OwnerParams p;
    p.ack_timeout_s = 0.5;
    p.republish_s = 1.0;
    return p;
  }

  void refresh(double t)
  {
    ++seq;
    owner.on_state(state(1, seq, t, 80.0), t);
    owner.on_state(state(2, seq, t, 70.0), t);
  }

  // The first step sends one order; returns it.
  wire::CoordinationOrder first_order()
  {
    const auto out = owner.step(0.0);
    EXPECT_EQ(out.orders.size(), 1u);
    EXPECT_TRUE(out.slots.empty());
    return out.orders.empty() ? wire::CoordinationOrder{} : out.orders.front();
  }

  // Order, both ACKs, decision: the published assignment.
  wire::SlotAssignment decided(std::uint64_t * order_seq = nullptr)
  {
    const auto order = first_order();
    owner.on_ack(ack(1, order.order_seq, 0.1), 0.1);
    owner.on_ack(ack(2, order.order_seq, 0.15), 0.15);
    const auto out = owner.step(0.2);
    EXPECT_TRUE(out.orders.empty());
    EXPECT_EQ(out.slots.size(), 1u);
    if (order_seq) {
      *order_seq = order.order_seq;
    }
    return out.slots.empty() ? wire::SlotAssignment{} : out.slots.front();
  }

  CrossroadOwner owner;
  std::uint64_t seq{0};
};

TEST_F(OwnerTwoAgents, OneOrderListsBothNearestFirst)
{
  const auto order = first_order();
  EXPECT_EQ(order.crossroad_id, kCrossroad);
  EXPECT_EQ(order.owner_id, kOwner);
  EXPECT_GT(order.order_seq, 0u);
  EXPECT_DOUBLE_EQ(order.stamp_s, 0.0);
  EXPECT_NEAR(order.ack_deadline_s, 0.5, kTol);
  EXPECT_EQ(order.vehicles, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(owner.counters().orders, 1u);
  // While the ACKs are awaited nothing more is sent.
  const auto out = owner.step(0.1);
  EXPECT_TRUE(out.orders.empty());
  EXPECT_TRUE(out.slots.empty());
  EXPECT_EQ(owner.counters().orders, 1u);
}

TEST_F(OwnerTwoAgents, ForeignOrStaleAcksAreRejectedOrIgnored)
{
  const auto order = first_order();
  owner.on_ack(ack(1, order.order_seq, 0.1, /*owner=*/9), 0.1);
  owner.on_ack(ack(1, order.order_seq, 0.1, kOwner, /*crossroad=*/6), 0.1);
  owner.on_ack(ack(1, order.order_seq + 1, 0.1), 0.1);
  owner.on_ack(ack(1, order.order_seq - 1, 0.1), 0.1);
  owner.on_ack(ack(3, order.order_seq, 0.1), 0.1);  // not addressed
  // The one to another owner is not ours to judge: ignored, not counted as rejected.
  EXPECT_EQ(owner.counters().rejected, 4u);
  EXPECT_EQ(owner.counters().acks, 0u);
  owner.on_ack(ack(1, order.order_seq, 0.1), 0.1);
  EXPECT_EQ(owner.counters().acks, 1u);
  owner.on_ack(ack(1, order.order_seq, 0.12), 0.12);  // duplicate: not counted twice
  EXPECT_EQ(owner.counters().acks, 1u);
  EXPECT_TRUE(owner.counters().round_trips_s.empty());  // round not complete yet
  owner.on_ack(ack(2, order.order_seq, 0.3), 0.3);
  EXPECT_EQ(owner.counters().acks, 2u);
  ASSERT_EQ(owner.counters().round_trips_s.size(), 1u);
  EXPECT_NEAR(owner.counters().round_trips_s[0], 0.3, kTol);
  EXPECT_EQ(owner.counters().round_trip_last_ack_from, std::vector<std::uint32_t>{2}) << "the slow end";
}

TEST_F(OwnerTwoAgents, AllAcksGiveTwoDisjointSlots)
{
  const auto a = decided();
  EXPECT_EQ(a.crossroad_id, kCrossroad);
  EXPECT_EQ(a.owner_id, kOwner);
  ASSERT_EQ(a.slots.size(), 2u);
  EXPECT_EQ(owner.counters().decisions, 1u);
  EXPECT_EQ(owner.counters().conflicts, 1u);  // two vehicles in play
  EXPECT_EQ(owner.counters().slots, 2u);
  EXPECT_EQ(owner.counters().orders_evaluated, 2u);  // 2!
  EXPECT_EQ(owner.counters().ack_timeouts, 0u);
  const wire::Slot * s1 = slot_of(a, 1);
  const wire::Slot * s2 = slot_of(a, 2);
  ASSERT_TRUE(s1 && s2);
  for (const wire::Slot * s : {s1, s2}) {
    EXPECT_FALSE(s->dynamic_obstacle);
    EXPECT_DOUBLE_EQ(s->x1_m, kEntry);
    EXPECT_DOUBLE_EQ(s->x2_m, kExit);
    // Crossing 15 m of region plus the 4 m body takes at least 19 m / 10 m/s.
    EXPECT_GE(s->t_exit_s - s->t_entry_s, 1.9 - kTol);
  }
  // Nobody can be there before standing-start kinematics allow (decided at t = 0.2).
  EXPECT_GE(s1->t_entry_s, 0.2 + from_rest_s(18.0) - 1e-6);
  EXPECT_GE(s2->t_entry_s, 0.2 + from_rest_s(28.0) - 1e-6);
  // Sorted by entry, ranked in that order, apart by at least the priority gap.
  EXPECT_LE(a.slots[0].t_entry_s, a.slots[1].t_entry_s);
  EXPECT_EQ(a.slots[0].rank, 0u);
  EXPECT_EQ(a.slots[1].rank, 1u);
  EXPECT_LE(a.slots[0].t_exit_s + params().priority.gap_s, a.slots[1].t_entry_s + kTol);
}

TEST_F(OwnerTwoAgents, AGivenUpCrossroadIsNeitherOrderedNorClaimedAndIsAdoptedAfresh)
{
  decided();
  owner.give_up(kCrossroad);
  EXPECT_FALSE(owner.owns(kCrossroad));
  EXPECT_TRUE(owner.heartbeat(0.3, 2.0).crossroads.empty());
  refresh(1.3);
  auto out = owner.step(1.3);
  EXPECT_TRUE(out.orders.empty()) << "no order for a crossroad given up";
  EXPECT_TRUE(out.slots.empty()) << "its granted slots are not republished";
  const auto rejected = owner.counters().rejected;
  owner.on_ack(ack(1, 1, 1.3), 1.3);
  EXPECT_EQ(owner.counters().rejected, rejected + 1) << "an ACK for it is rejected";
  // Adopted again, it starts from what it hears: both cars are ordered afresh, no old slot.
  owner.adopt(kCrossroad);
  EXPECT_EQ(owner.heartbeat(1.4, 2.0).crossroads, (std::vector<std::uint32_t>{kCrossroad}));
  out = owner.step(1.4);
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_TRUE(out.slots.empty());
}

TEST_F(OwnerTwoAgents, GrantedSlotsAreRepublishedUnchanged)
{
  const auto a = decided();
  // Nothing new right after: no order for vehicles holding slots, no republish yet.
  auto out = owner.step(0.5);
  EXPECT_TRUE(out.orders.empty());
  EXPECT_TRUE(out.slots.empty());
  refresh(1.3);
  out = owner.step(1.3);
  EXPECT_TRUE(out.orders.empty());
  ASSERT_EQ(out.slots.size(), 1u);
  ASSERT_EQ(out.slots[0].slots.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(out.slots[0].slots[i].vehicle_id, a.slots[i].vehicle_id);
    EXPECT_DOUBLE_EQ(out.slots[0].slots[i].t_entry_s, a.slots[i].t_entry_s);
    EXPECT_DOUBLE_EQ(out.slots[0].slots[i].t_exit_s, a.slots[i].t_exit_s);
  }
}

TEST_F(OwnerTwoAgents, LaterArrivalIsPlacedAroundTheGrantedSlots)
{
  const auto a = decided();
  // A third agent stands on lane 12, 30 m from the entry (from rest it is there in 5.5 s).
  owner.on_route(route(3, 12));
  owner.on_state(state(3, 1, 0.6, 66.0), 0.6);
  auto out = owner.step(0.6);
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{3}));
  owner.on_ack(ack(3, out.orders[0].order_seq, 0.7), 0.7);
  out = owner.step(0.8);
  ASSERT_EQ(out.slots.size(), 1u);
  const auto & b = out.slots[0];
  ASSERT_EQ(b.slots.size(), 3u);
  for (const std::uint32_t id : {1u, 2u}) {
    ASSERT_TRUE(slot_of(b, id));
    EXPECT_DOUBLE_EQ(slot_of(b, id)->t_entry_s, slot_of(a, id)->t_entry_s) << "moved " << id;
    EXPECT_DOUBLE_EQ(slot_of(b, id)->t_exit_s, slot_of(a, id)->t_exit_s) << "moved " << id;
  }
  const double gap = params().priority.gap_s;
  for (std::size_t i = 0; i + 1 < b.slots.size(); ++i) {
    EXPECT_EQ(b.slots[i].rank, i);
    EXPECT_LE(b.slots[i].t_exit_s + gap, b.slots[i + 1].t_entry_s + kTol);
  }
  EXPECT_GE(slot_of(b, 3)->t_entry_s, 0.8 + from_rest_s(30.0) - 1e-6);
}

TEST_F(OwnerTwoAgents, AnAgentIsOrderedOnceItCouldReachTheEntryWithinTheHorizon)
{
  decided();
  // At rest 42 m out it needs 6.5 s to the entry: beyond the 6 s horizon, no order yet.
  owner.on_route(route(3, 12));
  owner.on_state(state(3, 1, 0.6, 56.0), 0.6);
  EXPECT_TRUE(owner.step(0.6).orders.empty());
  // At 10 m/s, 44 m out (its nrp is 25 m before the entry) it is ordered at once.
  owner.on_state(state(3, 2, 0.7, 54.0, 10.0), 0.7);
  const auto out = owner.step(0.7);
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{3}));
}

TEST_F(OwnerTwoAgents, NoAckNoSlotAndANewOrderFollows)
{
  const auto order = first_order();
  auto out = owner.step(0.4);  // before the deadline: still waiting
  EXPECT_TRUE(out.orders.empty());
  EXPECT_TRUE(out.slots.empty());
  out = owner.step(0.6);
  EXPECT_EQ(owner.counters().ack_timeouts, 2u);
  EXPECT_EQ(owner.counters().slots, 0u);
  for (const auto & a : out.slots) {
    EXPECT_TRUE(a.slots.empty());
  }
  EXPECT_TRUE(out.orders.empty());
  // An ACK for the expired round is stale now.
  owner.on_ack(ack(1, order.order_seq, 0.65), 0.65);
  EXPECT_EQ(owner.counters().rejected, 1u);
  out = owner.step(0.7);
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_GT(out.orders[0].order_seq, order.order_seq);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{1, 2}));
}

// Round trips longer than the ACK timeout (an overloaded host) must not restart the exchange
// forever: an ACK of an earlier order of the same approach counts for the current round.
TEST_F(OwnerTwoAgents, LateAckOfTheSameApproachCountsInTheNextRound)
{
  const auto first = first_order();
  owner.on_ack(ack(2, first.order_seq, 0.1), 0.1);
  refresh(0.5);
  auto out = owner.step(0.5);  // deadline: 2 gets its slot, 1 did not answer
  ASSERT_EQ(owner.counters().ack_timeouts, 1u);
  out = owner.step(0.55);      // a new order for 1
  ASSERT_EQ(out.orders.size(), 1u);
  const auto second = out.orders[0];
  ASSERT_GT(second.order_seq, first.order_seq);
  owner.on_ack(ack(1, first.order_seq, 0.6), 0.6);  // 1's answer to the first order, late
  EXPECT_EQ(owner.counters().late_acks, 1u);
  EXPECT_EQ(owner.counters().rejected, 0u);
  out = owner.step(0.65);
  ASSERT_EQ(out.slots.size(), 1u);
  EXPECT_NE(slot_of(out.slots[0], 1), nullptr);
  EXPECT_NE(slot_of(out.slots[0], 2), nullptr);
}

TEST_F(OwnerTwoAgents, PartialAcksGrantOnlyTheAckedAgent)
{
  const auto order = first_order();
  owner.on_ack(ack(2, order.order_seq, 0.1), 0.1);
  auto out = owner.step(0.3);
  EXPECT_TRUE(out.slots.empty());  // waits for 1 until the deadline
  out = owner.step(0.5);
  EXPECT_EQ(owner.counters().ack_timeouts, 1u);
  // 1 did not ACK: treated as a dynamic obstacle, so its free window is reserved: from rest
  // over 18 m it enters at 0.5 + 4.243 s; its crossing is sized from 1 m less run-up, so with
  // 8.246 m/s, and takes 1.977 s for 19 m (8.0 m speeding up to 10 m/s in 0.877 s, 11.0 m at
  // 10 m/s), + 0.3 s pad: it is out at 7.020 s. 2 (free entry 0.5 + 5.29 s) is thereby delayed
  // and enters one 0.5 s gap later, at 7.520 s.
  EXPECT_EQ(owner.counters().conflicts, 1u);
  ASSERT_EQ(out.slots.size(), 1u);
  ASSERT_EQ(out.slots[0].slots.size(), 1u);  // the uncontrolled window is no slot
  EXPECT_EQ(out.slots[0].slots[0].vehicle_id, 2u);
  EXPECT_NEAR(out.slots[0].slots[0].t_entry_s, 7.5195, 1e-3);
  // The next order goes to the one still without a slot.
  out = owner.step(0.6);
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{1}));
}

TEST_F(OwnerTwoAgents, ReleaseWithTheOrderSeqRemovesTheSlot)
{
  std::uint64_t order_seq = 0;
  decided(&order_seq);
  owner.on_release(release(1, order_seq - 1));  // from a slot table older than the grant
  EXPECT_EQ(owner.counters().releases, 0u);
  owner.on_release(release(1, order_seq, /*owner=*/4));  // to another owner: ignored
  EXPECT_EQ(owner.counters().rejected, 0u);
  EXPECT_EQ(owner.counters().releases, 0u);
  owner.on_release(release(1, order_seq));
  EXPECT_EQ(owner.counters().releases, 1u);
  owner.on_release(release(1, order_seq));  // duplicate
  EXPECT_EQ(owner.counters().releases, 1u);
  const auto out = owner.step(0.4);
  ASSERT_EQ(out.slots.size(), 1u);
  ASSERT_EQ(out.slots[0].slots.size(), 1u);
  EXPECT_EQ(out.slots[0].slots[0].vehicle_id, 2u);
  EXPECT_EQ(out.slots[0].slots[0].rank, 0u);
  EXPECT_EQ(owner.counters().expired, 0u);
}

// Regression: a slot table carries the owner's latest order_seq, which vehicles quote in
// their Release; a later order (here for another crossroad) must not make it stale.
TEST(CrossroadOwner, ReleaseQuotingALaterSlotTableIsAccepted)
{
  OwnerParams p;
  CrossroadOwner owner(kOwner, {kCrossroad, 8}, p);
  owner.on_route(route(1, 10));
  owner.on_route(route(3, 12, false, 8));
  owner.on_state(state(1, 1, 0.0, 80.0), 0.0);
  owner.on_state(state(3, 1, 0.0, 80.0), 0.0);
  const auto first = owner.step(0.0);
  ASSERT_EQ(first.orders.size(), 2u);
  const auto & order5 = first.orders[0].crossroad_id == kCrossroad ? first.orders[0] : first.orders[1];
  owner.on_ack(ack(1, order5.order_seq, 0.1), 0.1);
  const auto out = owner.step(0.2);
  const wire::SlotAssignment * table = nullptr;
  for (const auto & a : out.slots) {
    if (a.crossroad_id == kCrossroad) {
      table = &a;
    }
  }
  ASSERT_NE(table, nullptr);
  ASSERT_NE(slot_of(*table, 1), nullptr);
  EXPECT_GT(table->order_seq, order5.order_seq);  // the order for crossroad 8 came later
  owner.on_release(release(1, table->order_seq));
  EXPECT_EQ(owner.counters().releases, 1u);
}

TEST_F(OwnerTwoAgents, VehicleThroughTheRegionLosesItsSlotWithoutExpiry)
{
  decided();
  // 1 drove through: its rear (s - 2) is past the exit at 115.
  owner.on_state(state(1, 100, 0.5, 118.0), 0.5);
  const auto out = owner.step(0.5);
  ASSERT_EQ(out.slots.size(), 1u);
  EXPECT_EQ(slot_of(out.slots[0], 1), nullptr);
  EXPECT_NE(slot_of(out.slots[0], 2), nullptr);
  EXPECT_EQ(owner.counters().expired, 0u);
}

TEST_F(OwnerTwoAgents, UnusedSlotExpiresAfterGrace)
{
  const auto a = decided();
  const double last_exit = std::max(a.slots[0].t_exit_s, a.slots[1].t_exit_s);
  const double t = last_exit + params().slot_grace_s + 0.1;
  refresh(t);  // both still waiting, states fresh
  const auto out = owner.step(t);
  EXPECT_EQ(owner.counters().expired, 2u);
  ASSERT_EQ(out.slots.size(), 1u);
  EXPECT_TRUE(out.slots[0].slots.empty());
  // Both are still there without a slot: they get a new order.
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{1, 2}));
}

TEST(CrossroadOwner, DynamicObstacleGetsNoOrder)
{
  CrossroadOwner owner(kOwner, {kCrossroad}, OwnerParams{});
  owner.on_route(route(7, 10, /*dynamic=*/true));
  owner.on_state(state(7, 1, 0.0, 80.0, 0.0, /*dynamic=*/true), 0.0);
  for (double t = 0.0; t < 2.0; t += 0.1) {
    const auto out = owner.step(t);
    EXPECT_TRUE(out.orders.empty()) << t;
    EXPECT_TRUE(out.slots.empty()) << t;
  }
  EXPECT_EQ(owner.counters().orders, 0u);
}

// Two agents queued on one in-lane: 2 stands 18 m before the entry, 1 comes up behind it at
// 10 m/s from 28 m. Alone, 1 would be at the entry first (2.8 s against 4.2 s from rest), but
// it cannot overtake 2: 2 crosses first and 1 after it.
TEST(CrossroadOwner, AQueuedAgentIsNeverOrderedBeforeTheCarAheadOfIt)
{
  OwnerParams p;
  CrossroadOwner owner(kOwner, {kCrossroad}, p);
  owner.on_route(route(1, 10));
  owner.on_route(route(2, 10));
  owner.on_state(state(1, 1, 0.0, 70.0, 10.0), 0.0);
  owner.on_state(state(2, 1, 0.0, 80.0), 0.0);
  const auto table = ordered_together(owner, 0.0);
  const wire::Slot * s1 = slot_of(table, 1);
  const wire::Slot * s2 = slot_of(table, 2);
  ASSERT_TRUE(s1 && s2);
  EXPECT_LT(s2->t_entry_s, s1->t_entry_s);
  EXPECT_GE(s1->t_entry_s, s2->t_exit_s + p.priority.gap_s - kTol);
}

// The deadlock seen at N = 100 on Krems: 1 holds a slot, then 2 departs between it and the
// region. 2's slot comes after 1's (granted slots stand), 1 cannot meet its slot behind 2 and
// gives it back; ordered again, 1 goes after 2, not into the gap its old slot left before 2's.
TEST(CrossroadOwner, AnAgentThatGaveItsSlotBackBehindANewcomerIsOrderedAfterIt)
{
  OwnerParams p;
  CrossroadOwner owner(kOwner, {kCrossroad}, p);
  owner.on_route(route(1, 10));
  owner.on_state(state(1, 1, 0.0, 60.0, 10.0), 0.0);
  const std::uint64_t first_grant = ordered_alone(owner, 1, 0.0).order_seq;
  // 2 appears standing 16 m before the entry, in front of 1 (so its slot comes after 1's).
  owner.on_route(route(2, 10));
  owner.on_state(state(2, 1, 0.2, 82.0), 0.2);
  owner.on_state(state(1, 2, 0.2, 62.0, 10.0), 0.2);
  ASSERT_TRUE(slot_of(ordered_alone(owner, 2, 0.2), 2));
  // 1 gives its slot back and is ordered again, close behind 2 at 8 m/s: on its own it would
  // reach the region in time to cross in the gap before 2's slot, which it cannot.
  owner.on_release(release(1, first_grant));
  EXPECT_EQ(owner.counters().releases, 1u);
  owner.on_state(state(1, 3, 0.4, 75.0, 8.0), 0.4);
  const auto table = ordered_alone(owner, 1, 0.4);
  const wire::Slot * s1 = slot_of(table, 1);
  const wire::Slot * s2 = slot_of(table, 2);
  ASSERT_TRUE(s1 && s2);
  EXPECT_GE(s1->t_entry_s, s2->t_exit_s + p.priority.gap_s - kTol);
}

// The deadlock seen at N = 100 on Krems (crossroads 34 and 35): 1 stands first in the lane,
// 2 behind it. 1 gives its slot back and is ordered again after 2's slot, which stands. 2
// cannot use that slot before 1 has gone, so the owner takes it back and orders 2 again,
// now behind 1; otherwise 1 waits for 2's slot to pass, and 2 behind 1 gives it back for
// ever, ahead of 1's every time.
// 1 stands 8 m before the entry, 2 behind it 16 m out, on in-lane 10; both are granted. Then 1,
// which did not set off (something held it), gives its slot back 1 s before 2's slot starts,
// and 2 is reported at s2 (m/s v2). Returns that time; 1 is not ordered again yet.
namespace
{
double leader_gives_back_before_its_follower(CrossroadOwner & owner, double s2, double v2)
{
  owner.on_route(route(1, 10));
  owner.on_route(route(2, 10));
  owner.on_state(state(1, 1, 0.0, 90.0), 0.0);
  owner.on_state(state(2, 1, 0.0, 82.0), 0.0);
  const auto table = ordered_together(owner, 0.0);
  if (!slot_of(table, 1) || !slot_of(table, 2)) {
    ADD_FAILURE() << "expected slots for 1 and 2";
    return 0.0;
  }
  const double t = slot_of(table, 2)->t_entry_s - 1.0;
  owner.on_state(state(1, 2, t, 90.0), t);
  owner.on_state(state(2, 2, t, s2, v2), t);
  owner.on_release(release(1, table.order_seq));
  return t;
}
}  // namespace

TEST(CrossroadOwner, ASlotBeforeTheSlotOfTheCarAheadInLaneIsTakenBack)
{
  OwnerParams p;
  CrossroadOwner owner(kOwner, {kCrossroad}, p);
  const double t = leader_gives_back_before_its_follower(owner, 82.0, 0.0);
  const double slot2_entry = t + 1.0;
  // By now 1 cannot be through before 2's slot, so its new one comes after it.
  const auto again = ordered_alone(owner, 1, t);
  const wire::Slot * s1 = slot_of(again, 1);
  ASSERT_TRUE(s1);
  ASSERT_GT(s1->t_entry_s, slot2_entry);
  EXPECT_EQ(owner.counters().revoked, 0u);
  // The next step takes 2's slot back (2 stands behind 1) and orders it again...
  auto out = owner.step(t + 0.2);
  EXPECT_EQ(owner.counters().revoked, 1u);
  ASSERT_EQ(out.slots.size(), 1u);
  EXPECT_EQ(slot_of(out.slots[0], 2), nullptr);
  EXPECT_NE(slot_of(out.slots[0], 1), nullptr);
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{2}));
  // ... and its new slot is behind 1's.
  owner.on_ack(ack(2, out.orders[0].order_seq, t + 0.25), t + 0.25);
  out = owner.step(t + 0.3);
  ASSERT_EQ(out.slots.size(), 1u);
  const wire::Slot * s2 = slot_of(out.slots[0], 2);
  ASSERT_TRUE(s2);
  EXPECT_GE(s2->t_entry_s, slot_of(out.slots[0], 1)->t_exit_s + p.priority.gap_s - kTol);
}

// A moving car's slot is never taken back: it may be committed.
TEST(CrossroadOwner, AMovingCarKeepsItsSlotBeforeTheCarAhead)
{
  CrossroadOwner owner(kOwner, {kCrossroad}, OwnerParams{});
  const double t = leader_gives_back_before_its_follower(owner, 84.0, 3.0);  // 2 creeps up at 3 m/s
  ASSERT_TRUE(slot_of(ordered_alone(owner, 1, t), 1));
  owner.step(t + 0.2);
  EXPECT_EQ(owner.counters().revoked, 0u);
}

TEST(CrossroadOwner, AgentSlotAvoidsTheDynamicObstacleWindow)
{
  OwnerParams p;
  CrossroadOwner owner(kOwner, {kCrossroad}, p);
  // The dynamic obstacle is 8 m from the entry on lane 10, the agent 3 m from it on lane 11:
  // the agent could be first, but the uncontrolled car keeps its window.
  owner.on_route(route(7, 10, true));
  owner.on_state(state(7, 1, 0.0, 90.0, 0.0, true), 0.0);
  owner.on_route(route(1, 11));
  owner.on_state(state(1, 1, 0.0, 95.0), 0.0);
  auto out = owner.step(0.0);
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{1}));
  owner.on_ack(ack(1, out.orders[0].order_seq, 0.05), 0.05);
  out = owner.step(0.1);
  ASSERT_EQ(out.slots.size(), 1u);
  ASSERT_EQ(out.slots[0].slots.size(), 1u);  // no slot is published for the obstacle
  const wire::Slot & s = out.slots[0].slots[0];
  EXPECT_EQ(s.vehicle_id, 1u);
  // The obstacle's free window, from rest: it reaches the entry after sqrt(8) s and then
  // needs at least (15 + 4) m / 10 m/s inside.
  const double do_entry = 0.1 + from_rest_s(8.0);
  const double do_exit_min = do_entry + 1.9;
  EXPECT_TRUE(s.t_exit_s + p.priority.gap_s <= do_entry + kTol ||
              s.t_entry_s - p.priority.gap_s >= do_exit_min - kTol)
    << "agent [" << s.t_entry_s << ", " << s.t_exit_s << "] vs obstacle from " << do_entry;
  EXPECT_GE(s.t_entry_s, 0.1 + from_rest_s(3.0) - 1e-6);
}

TEST(CrossroadOwner, ALoneAgentGetsASlotWithoutAlarmTwoWhoseWindowsMeetRaiseOne)
{
  CrossroadOwner owner(kOwner, {kCrossroad}, OwnerParams{});
  owner.on_route(route(1, 10));
  owner.on_state(state(1, 1, 0.0, 80.0), 0.0);  // 18 m out, alone
  auto out = owner.step(0.0);
  ASSERT_EQ(out.orders.size(), 1u);
  owner.on_ack(ack(1, out.orders[0].order_seq, 0.1), 0.1);
  out = owner.step(0.2);
  ASSERT_EQ(out.slots.size(), 1u);
  EXPECT_EQ(owner.counters().decisions, 1u);
  EXPECT_EQ(owner.counters().conflicts, 0u);
  // A second agent that arrives while 1's slot is still running: its window meets that slot.
  owner.on_route(route(2, 11));
  owner.on_state(state(2, 1, 0.3, 75.0, 5.0), 0.3);
  out = owner.step(0.3);
  ASSERT_EQ(out.orders.size(), 1u);
  owner.on_ack(ack(2, out.orders[0].order_seq, 0.4), 0.4);
  owner.step(0.5);
  EXPECT_EQ(owner.counters().decisions, 2u);
  EXPECT_EQ(owner.counters().conflicts, 1u);
}

TEST(CrossroadOwner, IgnoresCrossroadsItDoesNotOwnAndFarVehicles)
{
  CrossroadOwner owner(kOwner, {kCrossroad}, OwnerParams{});
  EXPECT_TRUE(owner.owns(kCrossroad));
  EXPECT_FALSE(owner.owns(6));
  owner.on_route(route(1, 10, false, /*crossroad=*/6));  // approaches 6, not ours
  owner.on_state(state(1, 1, 0.0, 80.0), 0.0);
  owner.on_route(route(2, 11));
  owner.on_state(state(2, 1, 0.0, 50.0), 0.0);  // 48 m > 45 m approach distance
  const auto out = owner.step(0.0);
  EXPECT_TRUE(out.orders.empty());
  const auto h = owner.heartbeat(1.0, 3.0);
  EXPECT_EQ(h.owner_id, kOwner);
  EXPECT_EQ(h.crossroads, (std::vector<std::uint32_t>{kCrossroad}));
  EXPECT_DOUBLE_EQ(h.lease_s, 3.0);
  EXPECT_GT(owner.heartbeat(2.0, 3.0).seq, h.seq);
}

TEST(CrossroadOwner, HeartbeatListsTheVehiclesItHearsNow)
{
  CrossroadOwner owner(kOwner, {kCrossroad}, OwnerParams{});
  owner.on_route(route(3, 10));
  owner.on_state(state(3, 1, 0.0, 60.0), 0.0);  // route and a state: heard
  owner.on_route(route(1, 11));
  owner.on_state(state(1, 1, 0.0, 50.0), 0.0);
  owner.on_state(state(2, 1, 0.0, 50.0), 0.0);  // a state without its route: cannot be ordered
  owner.on_route(route(4, 12));                   // a route, no state yet
  EXPECT_EQ(owner.heartbeat(1.0, 3.0).heard, (std::vector<std::uint32_t>{1, 3}));
  owner.on_state(state(3, 2, 1.5, 61.0), 1.5);
  // Vehicle 1's last state is 2.5 s old: the owner no longer hears it.
  EXPECT_EQ(owner.heartbeat(2.5, 3.0).heard, (std::vector<std::uint32_t>{3}));
}

TEST(CrossroadOwner, ReportsContactLostWithAVehicleNearOneOfItsCrossroadsAndRegained)
{
  CrossroadOwner owner(kOwner, {kCrossroad}, OwnerParams{});
  owner.on_route(route(1, 10));                    // still to pass ours (s 80 < exit 115)
  owner.on_route(route(2, 11, false, /*crossroad=*/6));  // passes another owner's only
  owner.on_route(route(3, 12));                    // past ours (s 120 > exit 115)
  owner.on_route(route(4, 13));                    // 101 m before ours: maybe not in our tiles
  std::uint64_t seq = 0;
  for (double t = 0.0; t <= 1.0 + kTol; t += 0.1) {
    ++seq;
    owner.on_state(state(1, seq, t, 80.0), t);
    owner.on_state(state(2, seq, t, 80.0), t);
    owner.on_state(state(3, seq, t, 120.0), t);
    owner.on_state(state(4, seq, t, kEntry - 101.0), t);
    owner.step(t);
  }
  EXPECT_TRUE(owner.take_contacts().empty());
  owner.step(2.9);  // 1.9 s of silence: not yet
  EXPECT_TRUE(owner.take_contacts().empty());
  owner.step(3.1);
  auto c = owner.take_contacts();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].vehicle_id, 1u);
  EXPECT_EQ(c[0].crossroad_id, kCrossroad);
  EXPECT_DOUBLE_EQ(c[0].entry_s_m, kEntry);
  EXPECT_NEAR(c[0].last_heard_s, 1.0, 1e-6);
  EXPECT_LT(c[0].regained_s, 0.0);
  EXPECT_EQ(owner.counters().contacts_lost, 1u);
  owner.step(3.5);  // reported once per silence
  EXPECT_TRUE(owner.take_contacts().empty());
  owner.on_state(state(1, seq + 1, 4.0, 81.0), 4.0);
  c = owner.take_contacts();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].regained_s, 4.0, 1e-9);
  EXPECT_DOUBLE_EQ(c[0].s_m, 81.0);
  owner.on_state(state(1, seq + 1, 4.0, 81.0), 4.1);  // a duplicate is no news
  EXPECT_TRUE(owner.take_contacts().empty());
  EXPECT_EQ(owner.counters().contacts_lost, 1u);
}

}  // namespace

// Krems 34 and 35 at N = 100: two crossroads of one owner, 1.6 m apart along the car's way.
// Ordered at each on its own, the car got slots it could not meet together (the second opened
// after it had to be in the first) and gave the first back every 2.6 s for minutes. Its pass
// of both is decided in one round: one window, clear at both, granted at both.
namespace
{
constexpr std::uint32_t kNext = 6;
constexpr double kNextEntry = kExit + 1.6;
constexpr double kNextExit = kNextEntry + 12.0;

const wire::SlotAssignment * table_of(const CrossroadOwner::Outbox & out, std::uint32_t crossroad)
{
  for (const auto & t : out.slots) {
    if (t.crossroad_id == crossroad) {
      return &t;
    }
  }
  return nullptr;
}
}  // namespace

TEST(CrossroadOwner, ACarsPassOfTwoCrossroadsItCannotWaitBetweenIsDecidedInOneWindow)
{
  OwnerParams p;
  CrossroadOwner owner(kOwner, {kCrossroad, kNext}, p);
  // 2 comes to the second crossroad alone, from another lane, and is granted first.
  owner.on_route(route(2, 11, false, kNext));
  owner.on_state(state(2, 1, 0.0, 80.0), 0.0);
  auto out = owner.step(0.0);
  ASSERT_EQ(out.orders.size(), 1u);
  owner.on_ack(ack(2, out.orders[0].order_seq, 0.05, kOwner, kNext), 0.05);
  out = owner.step(0.1);
  ASSERT_EQ(out.slots.size(), 1u);
  const wire::Slot * s2 = slot_of(out.slots[0], 2);
  ASSERT_TRUE(s2);
  const wire::Slot held2 = *s2;
  // 1 stands 18 m before the first crossroad; its way goes on into the second.
  auto r1 = route(1, 10);
  r1.stretches.push_back({kNext, 110, 210, kNextEntry, kNextExit, 0.0});
  owner.on_route(r1);
  owner.on_state(state(1, 1, 0.2, 80.0), 0.2);
  out = owner.step(0.2);
  ASSERT_EQ(out.orders.size(), 1u);  // not ordered at the second on its own
  EXPECT_EQ(out.orders[0].crossroad_id, kCrossroad);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{1}));
  owner.on_ack(ack(1, out.orders[0].order_seq, 0.25), 0.25);
  out = owner.step(0.3);
  const wire::SlotAssignment * first = table_of(out, kCrossroad);
  const wire::SlotAssignment * second = table_of(out, kNext);
  ASSERT_TRUE(first && second);
  const wire::Slot * a = slot_of(*first, 1);
  const wire::Slot * b = slot_of(*second, 1);
  ASSERT_TRUE(a && b);
  EXPECT_DOUBLE_EQ(a->t_entry_s, b->t_entry_s);
  EXPECT_DOUBLE_EQ(a->t_exit_s, b->t_exit_s);
  EXPECT_DOUBLE_EQ(a->x1_m, kEntry);
  EXPECT_DOUBLE_EQ(b->x1_m, kNextEntry);
  EXPECT_DOUBLE_EQ(b->x2_m, kNextExit);
  // Long enough to be through both: (kNextExit - kEntry + kLength) = 33.6 m, at most 10 m/s.
  EXPECT_GE(a->t_exit_s - a->t_entry_s, priority::fastest_travel(33.6, 10.0, 10.0, 2.0).time_s);
  // Clear of 2's slot at the second crossroad, which stands.
  const wire::Slot * still2 = slot_of(*second, 2);
  ASSERT_TRUE(still2);
  EXPECT_DOUBLE_EQ(still2->t_entry_s, held2.t_entry_s);
  EXPECT_TRUE(b->t_entry_s >= held2.t_exit_s + p.priority.gap_s - kTol ||
              b->t_exit_s + p.priority.gap_s <= held2.t_entry_s + kTol)
    << "1 [" << b->t_entry_s << ", " << b->t_exit_s << "] vs 2 [" << held2.t_entry_s << ", "
    << held2.t_exit_s << "]";
  EXPECT_EQ(owner.counters().slots, 3u);
}

// Once in the first region, a car without a slot at the next crossroad (it gave it back) is
// ordered there on its own: nothing before it is left to decide it with.
TEST(CrossroadOwner, ACarInTheFirstOfTwoCloseCrossroadsIsOrderedAtTheSecond)
{
  CrossroadOwner owner(kOwner, {kCrossroad, kNext}, OwnerParams{});
  auto r1 = route(1, 10);
  r1.stretches.push_back({kNext, 110, 210, kNextEntry, kNextExit, 0.0});
  owner.on_route(r1);
  owner.on_state(state(1, 1, 0.0, 104.0, 3.0), 0.0);  // front 6 m into the first region
  const auto out = owner.step(0.0);
  ASSERT_EQ(out.orders.size(), 1u);
  EXPECT_EQ(out.orders[0].crossroad_id, kNext);
  EXPECT_EQ(out.orders[0].vehicles, (std::vector<std::uint32_t>{1}));
}

}  // namespace coopnav::infrastructure::test
