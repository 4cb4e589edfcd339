// OwnershipTable: claims from heartbeats, leases, stale heartbeats, withdrawal and takeover.
#include <gtest/gtest.h>

#include "coopnav/traffic/ownership_table.hpp"
#include "wire_samples.hpp"

namespace coopnav::traffic::test
{
namespace
{

using coopnav::testing::heartbeat;
using Heard = OwnershipTable::Heard;

TEST(OwnershipTable, UnknownCrossroadHasNoOwner)
{
  OwnershipTable t;
  EXPECT_FALSE(t.owner_of(3, 0.0));
  ASSERT_EQ(t.update(heartbeat(1, 1, 10.0, {3, 4})), Heard::Taken);
  EXPECT_FALSE(t.owner_of(5, 10.0));
  EXPECT_EQ(t.owner_of(3, 10.0), 1u);
  EXPECT_TRUE(t.owns(1, 4, 11.0));
  EXPECT_FALSE(t.owns(2, 4, 11.0));
  EXPECT_EQ(t.crossroads_known(), 2u);
}

TEST(OwnershipTable, ClaimLapsesWithItsLeaseAndARenewalRestoresIt)
{
  OwnershipTable t;
  t.update(heartbeat(1, 1, 10.0, {3}, 2.0));
  EXPECT_TRUE(t.owns(1, 3, 12.0));
  EXPECT_FALSE(t.owner_of(3, 12.01)) << "lease of 2 s from stamp 10 s";
  t.update(heartbeat(1, 2, 12.5, {3}, 2.0));
  EXPECT_TRUE(t.owns(1, 3, 14.0));
}

TEST(OwnershipTable, ALapsedClaimIsStillToldForTheRecord)
{
  OwnershipTable t;
  EXPECT_FALSE(t.claim_on(3)) << "no heartbeat named it";
  t.update(heartbeat(1, 1, 10.0, {3}, 2.0));
  ASSERT_FALSE(t.owner_of(3, 13.0));
  const auto claim = t.claim_on(3);
  ASSERT_TRUE(claim) << "lapsed, but what a refused order is logged with";
  EXPECT_EQ(claim->owner, 1u);
  EXPECT_DOUBLE_EQ(claim->stamp_s, 10.0);
  EXPECT_DOUBLE_EQ(claim->expires_s, 12.0);
}

TEST(OwnershipTable, StaleDuplicatedOrReplayedHeartbeatsAreIgnored)
{
  OwnershipTable t;
  ASSERT_EQ(t.update(heartbeat(1, 5, 10.0, {3})), Heard::Taken);
  EXPECT_EQ(t.update(heartbeat(1, 5, 10.0, {3})), Heard::Stale);  // duplicate
  EXPECT_EQ(t.update(heartbeat(1, 4, 9.5, {7})), Heard::Stale);   // late: would have claimed 7
  EXPECT_FALSE(t.owner_of(7, 10.0));
  EXPECT_EQ(t.update(heartbeat(1, 3, 30.0, {3})), Heard::Stale);  // replayed seq with a fresh stamp
  EXPECT_FALSE(t.owner_of(3, 20.0)) << "the replay did not extend the lease";
}

TEST(OwnershipTable, AnOwnerWithdrawsACrossroadByNotNamingIt)
{
  OwnershipTable t;
  t.update(heartbeat(1, 1, 10.0, {3, 4}));
  t.update(heartbeat(1, 2, 10.5, {4}));
  EXPECT_FALSE(t.owner_of(3, 10.5));
  EXPECT_TRUE(t.owns(1, 4, 10.5));
}

TEST(OwnershipTable, AVehicleIsHeardWhileTheOwnersLatestHeartbeatListsIt)
{
  OwnershipTable t;
  EXPECT_FALSE(t.hears(1, 3).has_value()) << "no heartbeat of owner 1 yet";
  auto h = heartbeat(1, 1, 10.0, {3});
  h.heard = {7, 3};  // not ascending: the table does not rely on the sender's order
  ASSERT_EQ(t.update(h), Heard::Taken);
  EXPECT_EQ(t.hears(1, 3), true);
  EXPECT_EQ(t.hears(1, 7), true);
  EXPECT_EQ(t.hears(1, 5), false);
  EXPECT_FALSE(t.hears(2, 3).has_value());
  auto later = heartbeat(1, 2, 10.5, {3});
  later.heard = {7};
  t.update(later);
  EXPECT_EQ(t.hears(1, 3), false);
  auto stale = heartbeat(1, 1, 9.0, {3});
  stale.heard = {3, 5};
  EXPECT_EQ(t.update(stale), Heard::Stale);
  EXPECT_EQ(t.hears(1, 5), false) << "a stale heartbeat's list is not taken";
}

TEST(OwnershipTable, AVehicleIsHeardByAnOwnerWhileThatHeartbeatsLeaseHolds)
{
  OwnershipTable t;
  EXPECT_FALSE(t.heard_by_an_owner(3, 10.0)) << "no heartbeat yet";
  auto h = heartbeat(1, 1, 10.0, {3}, 2.0);
  h.heard = {5, 3};
  t.update(h);
  auto other = heartbeat(2, 1, 10.0, {4}, 10.0);
  other.heard = {8};
  t.update(other);
  EXPECT_TRUE(t.heard_by_an_owner(3, 12.0));
  EXPECT_TRUE(t.heard_by_an_owner(5, 11.0));
  EXPECT_FALSE(t.heard_by_an_owner(4, 11.0)) << "listed by nobody";
  EXPECT_FALSE(t.heard_by_an_owner(3, 12.1)) << "owner 1's lease lapsed: its list is old news";
  EXPECT_TRUE(t.heard_by_an_owner(8, 19.0)) << "owner 2's lease still holds";
  auto later = heartbeat(1, 2, 12.0, {3}, 2.0);
  later.heard = {5};
  t.update(later);
  EXPECT_FALSE(t.heard_by_an_owner(3, 12.5)) << "no longer listed";
  EXPECT_TRUE(t.heard_by_an_owner(5, 12.5));
}

TEST(OwnershipTable, ANewerClaimOfAnotherOwnerTakesOver)
{
  OwnershipTable t;
  t.update(heartbeat(1, 1, 10.0, {3, 4}));
  t.update(heartbeat(2, 1, 11.0, {3}));  // standby takes crossroad 3 over
  EXPECT_TRUE(t.owns(2, 3, 11.0));
  EXPECT_TRUE(t.owns(1, 4, 11.0));
  t.update(heartbeat(1, 2, 10.8, {3, 4}));  // the old owner's heartbeat, stamped before the takeover
  EXPECT_TRUE(t.owns(2, 3, 11.0)) << "an older claim does not win back the crossroad";
  t.update(heartbeat(2, 2, 11.5, {}));  // the standby hands it back
  EXPECT_FALSE(t.owner_of(3, 11.5)) << "until owner 1 claims it again";
  t.update(heartbeat(1, 3, 11.6, {3, 4}));
  EXPECT_TRUE(t.owns(1, 3, 11.6));
}

TEST(OwnershipTable, WhileTwoClaimsHoldTheCrossroadIsTheHigherOwnerIds)
{
  // Owner 1 stood still past its lease; standby 2 took crossroad 3 over. Back, owner 1 still
  // heartbeats it until it hears the standby: its claims are newer, and must not win.
  OwnershipTable t;
  t.update(heartbeat(2, 1, 10.0, {3}));
  t.update(heartbeat(1, 1, 10.5, {3, 4}));
  EXPECT_TRUE(t.owns(2, 3, 10.5)) << "a lower id does not take a held crossroad, however new";
  EXPECT_TRUE(t.owns(1, 4, 10.5)) << "an uncontested crossroad is its claimant's";
  t.update(heartbeat(2, 2, 11.0, {3}));
  t.update(heartbeat(1, 2, 11.5, {3, 4}));
  EXPECT_TRUE(t.owns(2, 3, 11.5));
  t.update(heartbeat(1, 3, 13.5, {3, 4}));  // the standby's lease ran out at 13.0
  EXPECT_TRUE(t.owns(1, 3, 13.5)) << "a lapsed claim is anybody's";
  t.update(heartbeat(2, 3, 13.6, {3}));
  EXPECT_TRUE(t.owns(2, 3, 13.6)) << "a higher id takes a held crossroad";
}

// The Hostile fleet test of 2026-12-22: a peer heartbeating every crossroad as owner 77 took
// them all from the fleet's one owner, the higher id winning a contested crossroad.
TEST(OwnershipTable, AnIdThatIsNoConfiguredOwnerTakesNothing)
{
  OwnershipTable t(2);  // owners 0 and 1
  ASSERT_EQ(t.update(heartbeat(1, 1, 10.0, {3})), Heard::Taken);
  EXPECT_EQ(t.update(heartbeat(77, 1, 10.5, {3, 4})), Heard::Foreign);
  EXPECT_EQ(t.update(heartbeat(2, 1, 10.5, {3, 4})), Heard::Foreign) << "ids are 0 .. owners - 1";
  EXPECT_TRUE(t.owns(1, 3, 10.5));
  EXPECT_FALSE(t.owner_of(4, 10.5));
  EXPECT_FALSE(t.hears(77, 5)) << "nor is what it hears kept";
  OwnershipTable any;
  EXPECT_EQ(any.update(heartbeat(77, 1, 10.5, {3})), Heard::Taken) << "0 owners: every id counts";
}

}  // namespace
}  // namespace coopnav::traffic::test
