// Platoon membership (pilot surveillance): the join handshake, leaving, merging, and what a
// lost or late message may do (delay a join, never make a wrong leader).
#include <gtest/gtest.h>

#include "coopnav/vehicle/platooning.hpp"

namespace v = coopnav::vehicle;
namespace wire = coopnav::wire;

namespace
{

v::CarAhead ahead_of(std::uint32_t id, double gap, std::uint32_t platoon = wire::kNone)
{
  v::CarAhead a;
  a.id = id;
  a.gap_m = gap;
  a.platoon_id = platoon;
  return a;
}

// Delivers every message one side sent to the other (a perfect channel).
void deliver(v::Platooning & from, v::Platooning & to, double now)
{
  for (const auto & m : from.take_outgoing()) {
    to.on_message(m, now);
  }
}

}  // namespace

TEST(Platooning, JoinsAfterTheCarAheadAccepts)
{
  v::Platooning follower(2, true);
  v::Platooning leader(1, true);
  follower.update(ahead_of(1, 15.0), 0.0);
  EXPECT_FALSE(follower.following());  // asked, not yet accepted
  deliver(follower, leader, 0.05);
  deliver(leader, follower, 0.1);
  EXPECT_TRUE(follower.following());
  EXPECT_EQ(follower.leader_id(), 1u);
  EXPECT_EQ(follower.platoon_id(), 1u);  // the leader's id names a new platoon
  EXPECT_EQ(leader.platoon_id(), 1u);
  EXPECT_EQ(follower.joins(), 1);
  EXPECT_NEAR(follower.time_following_s(3.1), 3.0, 1e-12);
}

TEST(Platooning, FarCarsAndDynamicObstaclesAreNotJoined)
{
  v::Platooning follower(2, true);
  follower.update(ahead_of(1, 30.0), 0.0);  // beyond join_gap_m
  EXPECT_TRUE(follower.take_outgoing().empty());
  v::CarAhead dyn = ahead_of(1, 10.0);
  dyn.agent = false;
  follower.update(dyn, 0.1);
  EXPECT_TRUE(follower.take_outgoing().empty());
  v::CarAhead diverging = ahead_of(1, 10.0);
  diverging.same_next_lane = false;
  follower.update(diverging, 0.2);
  EXPECT_TRUE(follower.take_outgoing().empty());
  v::Platooning obstacle(3, false);  // a dynamic obstacle asks nobody
  obstacle.update(ahead_of(1, 10.0), 0.0);
  EXPECT_TRUE(obstacle.take_outgoing().empty());
}

TEST(Platooning, LostAcceptOnlyDelaysTheJoin)
{
  v::Platooning follower(2, true);
  v::Platooning leader(1, true);
  follower.update(ahead_of(1, 15.0), 0.0);
  deliver(follower, leader, 0.05);
  leader.take_outgoing();  // the accept is lost
  follower.update(ahead_of(1, 15.0), 0.5);
  EXPECT_TRUE(follower.take_outgoing().empty()) << "retried before retry_s";
  follower.update(ahead_of(1, 15.0), 1.0);
  deliver(follower, leader, 1.05);
  deliver(leader, follower, 1.1);
  EXPECT_TRUE(follower.following());
  EXPECT_EQ(follower.joins(), 1);
}

TEST(Platooning, LateAcceptFromACarNoLongerAskedIsIgnored)
{
  v::Platooning follower(3, true);
  v::Platooning first(1, true);
  follower.update(ahead_of(1, 15.0), 0.0);
  deliver(follower, first, 0.05);  // first accepts, but the answer is late
  follower.update(ahead_of(2, 12.0), 1.5);  // another car cut in; we ask it instead
  follower.take_outgoing();
  deliver(first, follower, 1.6);
  EXPECT_FALSE(follower.following());
  deliver(follower, first, 1.7);  // ... and the car that accepted hears it has no follower
  EXPECT_TRUE(first.followers().empty());
}

TEST(Platooning, LeavesWhenRoutesDivergeOrTheGapOpens)
{
  v::Platooning follower(2, true);
  v::Platooning leader(1, true);
  follower.update(ahead_of(1, 15.0), 0.0);
  deliver(follower, leader, 0.0);
  deliver(leader, follower, 0.0);
  ASSERT_TRUE(follower.following());
  follower.update(ahead_of(1, 35.0), 1.0);  // inside the hysteresis: stays
  EXPECT_TRUE(follower.following());
  v::CarAhead diverging = ahead_of(1, 15.0);
  diverging.same_next_lane = false;
  follower.update(diverging, 2.0);
  EXPECT_FALSE(follower.following());
  deliver(follower, leader, 2.0);
  EXPECT_TRUE(leader.followers().empty());
  EXPECT_EQ(leader.platoon_id(), wire::kNone);
  EXPECT_NEAR(follower.time_following_s(10.0), 2.0, 1e-12);
}

TEST(Platooning, ALeaderThatJoinsMergesItsPlatoon)
{
  v::Platooning front(1, true);
  v::Platooning middle(2, true);
  v::Platooning back(3, true);
  back.update(ahead_of(2, 15.0), 0.0);
  deliver(back, middle, 0.0);
  deliver(middle, back, 0.0);
  ASSERT_EQ(back.platoon_id(), 2u);
  middle.update(ahead_of(1, 15.0), 1.0);
  deliver(middle, front, 1.0);
  deliver(front, middle, 1.0);
  EXPECT_EQ(middle.platoon_id(), 1u);
  EXPECT_EQ(middle.merges(), 1);
  // The back car learns the new platoon from its leader's state.
  back.update(ahead_of(2, 15.0, middle.platoon_id()), 1.1);
  EXPECT_EQ(back.platoon_id(), 1u);
  EXPECT_EQ(back.leader_id(), 2u);
}

TEST(Platooning, NoCycleWhenALeaderAndItsFollowerSeeEachOtherAhead)
{
  v::Platooning a(1, true);
  v::Platooning b(2, true);
  b.update(ahead_of(1, 10.0), 0.0);
  deliver(b, a, 0.05);
  deliver(a, b, 0.1);
  ASSERT_TRUE(b.following());
  ASSERT_EQ(b.leader_id(), 1u);
  // The leader now sees its follower ahead of it (positions seen swapped): it does not ask it.
  a.update(ahead_of(2, 10.0, 1), 0.2);
  EXPECT_TRUE(a.take_outgoing().empty());
  EXPECT_FALSE(a.following());
  // A join request from the car we follow, or from the car we have asked, is not accepted.
  v::Platooning c(3, true);
  c.update(ahead_of(4, 10.0), 0.3);  // c asks 4
  c.take_outgoing();
  v::Platooning d(4, true);
  d.update(ahead_of(3, 10.0), 0.3);  // and 4 asks c at the same time
  deliver(d, c, 0.35);
  EXPECT_TRUE(c.take_outgoing().empty()) << "c accepted the car it asked to follow";
  b.on_message([] {
    wire::PlatoonMessage m;
    m.sender_id = 1;
    m.target_id = 2;
    m.event = wire::PlatoonEvent::PLATOON_JOIN_REQUEST;
    return m;
  }(), 0.4);
  EXPECT_TRUE(b.take_outgoing().empty()) << "b accepted its own leader as a follower";
  EXPECT_TRUE(b.following());
}
