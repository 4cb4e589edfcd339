// TrafficPicture: sample ordering, forgetting, and where a vehicle stands w.r.t. a crossroad.
#include <gtest/gtest.h>

#include "coopnav/traffic/traffic_picture.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::traffic::test
{
namespace
{

constexpr double kTol = 1e-9;
constexpr std::uint32_t kCrossroad = 7;

wire::VehicleState state(std::uint32_t id, std::uint64_t seq, double stamp, double s, double v,
                         double length = 4.0)
{
  wire::VehicleState st;
  st.vehicle_id = id;
  st.seq = seq;
  st.stamp_s = stamp;
  st.kind = wire::VehicleKind::KIND_AGENT;
  st.state = wire::LayerState::STATE_FREE;
  st.s_m = s;
  st.v_mps = v;
  st.route_seq = 1;
  st.crossroad_id = wire::kNone;
  st.length_m = length;
  st.width_m = 1.8;
  return st;
}

// Passes crossroad 7 twice ([100, 120] from lane 1, [300, 320] from lane 5) and crossroad 9
// once ([200, 215] from lane 3).
wire::RouteAnnouncement route(std::uint32_t id, std::uint32_t route_seq = 1,
                              std::uint32_t in_edge = 1)
{
  wire::RouteAnnouncement r;
  r.vehicle_id = id;
  r.route_seq = route_seq;
  r.kind = wire::VehicleKind::KIND_AGENT;
  r.stretches.push_back({kCrossroad, in_edge, 2, 100.0, 120.0});
  r.stretches.push_back({9, 3, 4, 200.0, 215.0});
  r.stretches.push_back({kCrossroad, 5, 6, 300.0, 320.0});
  r.length_m = 400.0;
  r.v_max_mps = 10.0;
  r.a_max_mps2 = 2.0;
  r.vehicle_length_m = 4.0;
  return r;
}

TEST(TrafficPicture, StateUpdatesKeepTheNewestSeq)
{
  TrafficPicture pic;
  EXPECT_TRUE(pic.update(state(3, 5, 1.0, 10.0, 2.0), 1.1));
  ASSERT_NE(pic.find(3), nullptr);
  EXPECT_EQ(pic.find(3)->state->seq, 5u);
  EXPECT_DOUBLE_EQ(pic.find(3)->received_s, 1.1);
  // Equal and older seq: ignored, nothing changes (not even the receive time).
  EXPECT_FALSE(pic.update(state(3, 5, 1.5, 99.0, 2.0), 2.0));
  EXPECT_FALSE(pic.update(state(3, 4, 0.9, 98.0, 2.0), 2.0));
  EXPECT_DOUBLE_EQ(pic.find(3)->state->s_m, 10.0);
  EXPECT_DOUBLE_EQ(pic.find(3)->received_s, 1.1);
  EXPECT_TRUE(pic.update(state(3, 6, 1.2, 11.0, 2.0), 1.3));
  EXPECT_DOUBLE_EQ(pic.find(3)->state->s_m, 11.0);
  EXPECT_DOUBLE_EQ(pic.find(3)->received_s, 1.3);
  EXPECT_EQ(pic.find(4), nullptr);
}

TEST(TrafficPicture, OwnSamplesAreIgnored)
{
  TrafficPicture pic;
  pic.set_self(3);
  EXPECT_FALSE(pic.update(state(3, 1, 0.0, 0.0, 0.0), 0.0));
  EXPECT_FALSE(pic.update(route(3)));
  EXPECT_EQ(pic.find(3), nullptr);
  EXPECT_TRUE(pic.vehicles().empty());
  EXPECT_TRUE(pic.update(state(4, 1, 0.0, 0.0, 0.0), 0.0));
}

TEST(TrafficPicture, OlderRoutesAreIgnored)
{
  TrafficPicture pic;
  EXPECT_TRUE(pic.update(route(3, 2)));
  EXPECT_FALSE(pic.update(route(3, 1)));
  EXPECT_EQ(pic.find(3)->route->route_seq, 2u);
  EXPECT_TRUE(pic.update(route(3, 3)));
  EXPECT_EQ(pic.find(3)->route->route_seq, 3u);
  // A route alone (no state yet) is known but not on the road.
  EXPECT_FALSE(pic.find(3)->on_road());
}

TEST(TrafficPicture, DynamicObstacleFromStateOrRoute)
{
  TrafficPicture pic;
  auto r = route(3);
  r.kind = wire::VehicleKind::KIND_DYNAMIC_OBSTACLE;
  pic.update(r);
  EXPECT_TRUE(pic.find(3)->dynamic_obstacle());
  auto st = state(4, 1, 0.0, 0.0, 0.0);
  st.kind = wire::VehicleKind::KIND_DYNAMIC_OBSTACLE;
  pic.update(st, 0.0);
  EXPECT_TRUE(pic.find(4)->dynamic_obstacle());
  pic.update(state(5, 1, 0.0, 0.0, 0.0), 0.0);
  EXPECT_FALSE(pic.find(5)->dynamic_obstacle());
}

TEST(TrafficPicture, ForgetStaleDropsEndedAndSilentVehicles)
{
  TrafficPicture pic;
  pic.update(state(1, 1, 0.0, 0.0, 0.0), 0.0);   // silent since 0
  pic.update(state(2, 1, 9.5, 0.0, 0.0), 9.5);   // fresh
  auto ended = state(3, 1, 9.9, 0.0, 0.0);
  ended.state = wire::LayerState::STATE_END;
  pic.update(ended, 9.9);                         // fresh but ended
  pic.update(state(4, 1, 8.5, 0.0, 0.0), 8.5);   // exactly 1.5 s old at 10: kept (not older)
  // Staleness is measured on the local receive time, not on the sender's stamp.
  pic.update(state(5, 1, 0.0, 0.0, 0.0), 9.8);
  ASSERT_EQ(pic.vehicles().size(), 5u);
  pic.forget_stale(10.0, 1.5);
  EXPECT_EQ(pic.find(1), nullptr);
  EXPECT_NE(pic.find(2), nullptr);
  EXPECT_EQ(pic.find(3), nullptr);
  EXPECT_NE(pic.find(4), nullptr);
  EXPECT_NE(pic.find(5), nullptr);
}

TEST(TrafficPicture, ForgetStaleKeepsTheSilentVehiclesItIsToldTo)
{
  TrafficPicture pic;
  pic.update(state(1, 1, 0.0, 0.0, 0.0), 0.0);
  pic.update(state(2, 1, 0.0, 0.0, 0.0), 0.0);
  pic.update(state(3, 1, 9.5, 0.0, 0.0), 9.5);
  std::vector<std::uint32_t> asked;
  pic.forget_stale(10.0, 1.5, [&](std::uint32_t id, const KnownVehicle & v) {
    asked.push_back(id);
    EXPECT_TRUE(v.state.has_value());
    return id == 2;
  });
  EXPECT_EQ(asked, (std::vector<std::uint32_t>{1, 2})) << "asked only about the silent ones";
  EXPECT_EQ(pic.find(1), nullptr);
  ASSERT_NE(pic.find(2), nullptr);
  EXPECT_TRUE(pic.find(2)->on_road()) << "kept with its state";
  EXPECT_NE(pic.find(3), nullptr);
}

TEST(TrafficPicture, ASilentVehicleKeepsItsRouteForWhenItIsHeardAgain)
{
  // An owner stops hearing a car while it drives through tiles far from its crossroads; the
  // route (latched, delivered once) must survive, or the car is never ordered again.
  TrafficPicture pic;
  pic.update(route(3));
  pic.update(state(3, 1, 0.0, 80.0, 5.0), 0.0);
  pic.forget_stale(10.0, 5.0);
  ASSERT_NE(pic.find(3), nullptr);
  EXPECT_FALSE(pic.find(3)->state);
  EXPECT_FALSE(pic.find(3)->on_road());
  EXPECT_TRUE(pic.approaching(kCrossroad, 45.0, 10.0).empty());
  pic.update(state(3, 2, 20.0, 80.0, 5.0), 20.0);
  EXPECT_EQ(pic.approaching(kCrossroad, 45.0, 20.0).size(), 1u);
}

TEST(TrafficPicture, ApproachExtrapolatesAtConstantSpeed)
{
  TrafficPicture pic;
  pic.update(route(3));
  pic.update(state(3, 1, 10.0, 80.0, 5.0), 10.0);
  const KnownVehicle & v = *pic.find(3);
  // At the stamp: front at 80 + 2 = 82, 18 m before the entry at 100.
  auto a = pic.approach(v, kCrossroad, 10.0);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->vehicle_id, 3u);
  EXPECT_NEAR(a->front_to_entry_m, 18.0, kTol);
  EXPECT_FALSE(a->inside);
  EXPECT_DOUBLE_EQ(a->v_mps, 5.0);
  ASSERT_NE(a->stretch, nullptr);
  EXPECT_EQ(a->stretch->in_edge, 1u);
  EXPECT_DOUBLE_EQ(a->stretch->s_entry_m, 100.0);
  // Before the stamp the vehicle is not moved back.
  EXPECT_NEAR(pic.approach(v, kCrossroad, 9.0)->front_to_entry_m, 18.0, kTol);
  // 2 s later: s = 90, front 92, 8 m to go.
  EXPECT_NEAR(pic.approach(v, kCrossroad, 12.0)->front_to_entry_m, 8.0, kTol);
  // 4 s later: s = 100, the front is 2 m in.
  a = pic.approach(v, kCrossroad, 14.0);
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->front_to_entry_m, -2.0, kTol);
  EXPECT_TRUE(a->inside);
  // s = 121: the rear at 119 is still inside [100, 120].
  a = pic.approach(v, kCrossroad, 18.2);
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->inside);
  EXPECT_EQ(a->stretch->in_edge, 1u);
  // s = 123: the rear at 121 has left the first pass; the next pass of 7 is the one ahead:
  // its entry 300 - (123 + 2) = 175 m away.
  a = pic.approach(v, kCrossroad, 18.6);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->stretch->in_edge, 5u);
  EXPECT_NEAR(a->front_to_entry_m, 175.0, 1e-6);
  EXPECT_FALSE(a->inside);
  // s = 80 + 5 * 50 = 330: rear 328 past 320, no pass of 7 left.
  EXPECT_FALSE(pic.approach(v, kCrossroad, 60.0));
  // Crossroad 9 is passed once, and 42 is not on the route.
  EXPECT_NEAR(pic.approach(v, 9, 10.0)->front_to_entry_m, 200.0 - 82.0, kTol);
  EXPECT_FALSE(pic.approach(v, 42, 10.0));
}

TEST(TrafficPicture, ApproachUsesTheVehicleLength)
{
  TrafficPicture pic;
  pic.update(route(3));
  pic.update(state(3, 1, 0.0, 80.0, 0.0, 10.0), 0.0);  // a 10 m truck
  EXPECT_NEAR(pic.approach(*pic.find(3), kCrossroad, 0.0)->front_to_entry_m, 15.0, kTol);
  // Its rear at 124 - 5 = 119 is still in; at 126 - 5 = 121 it is through.
  pic.update(state(3, 2, 0.0, 124.0, 0.0, 10.0), 0.0);
  EXPECT_TRUE(pic.approach(*pic.find(3), kCrossroad, 0.0)->inside);
  pic.update(state(3, 3, 0.0, 126.0, 0.0, 10.0), 0.0);
  EXPECT_EQ(pic.approach(*pic.find(3), kCrossroad, 0.0)->stretch->in_edge, 5u);
}

TEST(TrafficPicture, ApproachNeedsMatchingRouteAndARunningVehicle)
{
  TrafficPicture pic;
  // State without route.
  pic.update(state(3, 1, 0.0, 80.0, 5.0), 0.0);
  EXPECT_FALSE(pic.approach(*pic.find(3), kCrossroad, 0.0));
  // Route of another version than the state's route_seq (state says 1).
  pic.update(route(3, 2));
  EXPECT_FALSE(pic.approach(*pic.find(3), kCrossroad, 0.0));
  auto st = state(3, 2, 0.0, 80.0, 5.0);
  st.route_seq = 2;
  pic.update(st, 0.0);
  EXPECT_TRUE(pic.approach(*pic.find(3), kCrossroad, 0.0));
  // Ended.
  st.seq = 3;
  st.state = wire::LayerState::STATE_END;
  pic.update(st, 0.0);
  EXPECT_FALSE(pic.approach(*pic.find(3), kCrossroad, 0.0));
}

// A replan: route 2 arrives before the state of version 2; until then the state's version is
// the previous route's, which still places the car (the two agree up to the replan point).
TEST(TrafficPicture, AReplannedCarStaysPlacedWhileItsRouteAndStateVersionsCatchUp)
{
  TrafficPicture pic;
  pic.update(route(3, 1));
  pic.update(state(3, 1, 0.0, 80.0, 5.0), 0.0);
  ASSERT_TRUE(pic.approach(*pic.find(3), 9, 0.0));
  auto replanned = route(3, 2);
  replanned.stretches.erase(replanned.stretches.begin() + 1);  // no longer through crossroad 9
  pic.update(replanned);
  EXPECT_TRUE(pic.approach(*pic.find(3), 9, 0.0)) << "state version 1: the route before";
  auto st = state(3, 2, 0.0, 80.0, 5.0);
  st.route_seq = 2;
  pic.update(st, 0.0);
  EXPECT_FALSE(pic.approach(*pic.find(3), 9, 0.0)) << "state version 2: the new route";
  EXPECT_TRUE(pic.approach(*pic.find(3), kCrossroad, 0.0));
  // A version neither route has: not placed.
  st.seq = 3;
  st.route_seq = 3;
  pic.update(st, 0.0);
  EXPECT_FALSE(pic.approach(*pic.find(3), kCrossroad, 0.0));
}

TEST(TrafficPicture, ApproachingFiltersByRange)
{
  TrafficPicture pic;
  // Fronts at 62, 82, 105 (inside), and 40 m / 18 m / -5 m to the entry; 4 has ended and 5
  // has left the first pass (its rear at 128 > 120) and is 170 m from the second.
  const double s[] = {60.0, 80.0, 103.0, 90.0, 130.0};
  for (std::uint32_t id = 1; id <= 5; ++id) {
    pic.update(route(id));
    auto st = state(id, 1, 0.0, s[id - 1], 0.0);
    if (id == 4) {
      st.state = wire::LayerState::STATE_END;
    }
    pic.update(st, 0.0);
  }
  auto ids = [](const std::vector<Approach> & as) {
    std::vector<std::uint32_t> out;
    for (const auto & a : as) {
      out.push_back(a.vehicle_id);
    }
    return out;
  };
  EXPECT_EQ(ids(pic.approaching(kCrossroad, 30.0, 0.0)), (std::vector<std::uint32_t>{2, 3}));
  EXPECT_EQ(ids(pic.approaching(kCrossroad, 40.0, 0.0)), (std::vector<std::uint32_t>{1, 2, 3}));
  EXPECT_EQ(ids(pic.approaching(kCrossroad, 200.0, 0.0)),
            (std::vector<std::uint32_t>{1, 2, 3, 5}));
  EXPECT_EQ(ids(pic.approaching(kCrossroad, -1.0, 0.0)), (std::vector<std::uint32_t>{3}));
  EXPECT_TRUE(pic.approaching(42, 1000.0, 0.0).empty());
}

TEST(TrafficPicture, FirstInLaneAndTheCarAhead)
{
  TrafficPicture pic;
  pic.update(route(1, 1, 1));
  pic.update(route(2, 1, 1));
  pic.update(route(3, 1, 11));  // same crossroad, another in-lane
  pic.update(route(4, 1, 1));
  pic.update(state(1, 1, 0.0, 90.0, 0.0), 0.0);  // 8 m to go
  pic.update(state(2, 1, 0.0, 70.0, 0.0), 0.0);  // 28 m, queued behind 1
  pic.update(state(3, 1, 0.0, 95.0, 0.0), 0.0);  // 3 m, but not in lane 1
  const auto here = pic.approaching(kCrossroad, 50.0, 0.0);
  ASSERT_EQ(here.size(), 3u);
  EXPECT_TRUE(first_in_lane(here[0], here));
  EXPECT_FALSE(first_in_lane(here[1], here));
  EXPECT_TRUE(first_in_lane(here[2], here));
  // Once 1 is inside the region it no longer heads the queue: 2 does.
  pic.update(state(1, 2, 0.0, 101.0, 0.0), 0.0);
  pic.update(state(4, 1, 0.0, 40.0, 0.0), 0.0);  // 58 m, behind 2
  const auto later = pic.approaching(kCrossroad, 100.0, 0.0);
  ASSERT_EQ(later.size(), 4u);
  ASSERT_TRUE(later[0].inside);
  EXPECT_TRUE(first_in_lane(later[1], later));
  EXPECT_FALSE(first_in_lane(later[3], later));
  // The car directly ahead of 4 is 2 (not the one in the region, nor another lane's).
  ASSERT_NE(car_ahead_in_lane(later[3], later), nullptr);
  EXPECT_EQ(car_ahead_in_lane(later[3], later)->vehicle_id, 2u);
  EXPECT_EQ(car_ahead_in_lane(later[1], later), nullptr);
}

}  // namespace
}  // namespace coopnav::traffic::test
