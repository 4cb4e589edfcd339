// CollisionMonitor: footprints centred on the broadcast x, y, one collision per overlap.
#include <cmath>

#include <gtest/gtest.h>

#include "coopnav/observer/collision_monitor.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::observer::test
{
namespace
{

// A 4 m x 1.8 m car centred at (x, y).
wire::VehicleState car(std::uint32_t id, std::uint64_t seq, double stamp, double x, double y,
                       double theta = 0.0, double v = 0.0)
{
  wire::VehicleState st;
  st.vehicle_id = id;
  st.seq = seq;
  st.stamp_s = stamp;
  st.kind = wire::VehicleKind::KIND_AGENT;
  st.state = wire::LayerState::STATE_FREE;
  st.x_m = x;
  st.y_m = y;
  st.theta_rad = theta;
  st.v_mps = v;
  st.length_m = 4.0;
  st.width_m = 1.8;
  return st;
}

TEST(CollisionMonitor, OneCollisionWhileTheOverlapLasts)
{
  CollisionMonitor mon;
  mon.update(car(1, 1, 0.0, 0.0, 0.0));
  mon.update(car(2, 1, 0.0, 3.0, 0.0));  // centres 3 m apart, 4 m long: 1 m overlap
  auto started = mon.check(0.0);
  ASSERT_EQ(started.size(), 1u);
  EXPECT_EQ(started[0].a, 1u);
  EXPECT_EQ(started[0].b, 2u);
  EXPECT_DOUBLE_EQ(started[0].t_s, 0.0);
  EXPECT_DOUBLE_EQ(started[0].bx_m, 3.0);
  EXPECT_TRUE(started[0].involves_agent);
  // Still overlapping (fresh states): nothing new.
  mon.update(car(1, 2, 0.2, 0.0, 0.0));
  mon.update(car(2, 2, 0.2, 3.0, 0.0));
  EXPECT_TRUE(mon.check(0.2).empty());
  EXPECT_TRUE(mon.check(0.3).empty());
  EXPECT_EQ(mon.collisions().size(), 1u);
  // Apart, then together again: a second collision.
  mon.update(car(2, 3, 0.4, 10.0, 0.0));
  EXPECT_TRUE(mon.check(0.4).empty());
  mon.update(car(2, 4, 0.5, 3.5, 0.0));
  mon.update(car(1, 3, 0.5, 0.0, 0.0));
  started = mon.check(0.5);
  ASSERT_EQ(started.size(), 1u);
  EXPECT_DOUBLE_EQ(started[0].t_s, 0.5);
  EXPECT_EQ(mon.collisions().size(), 2u);
}

TEST(CollisionMonitor, StatesAreMovedOnToTheTestTime)
{
  CollisionMonitor mon(0.0, 2.0);
  mon.update(car(1, 1, 0.0, 0.0, 0.0));
  // Coming head-on at 5 m/s from 10 m: at t = 1 the centre is at 5 (1 m gap), at 1.5 at 2.5.
  mon.update(car(2, 1, 0.0, 10.0, 0.0, M_PI, 5.0));
  EXPECT_TRUE(mon.check(1.0).empty());
  const auto started = mon.check(1.5);
  ASSERT_EQ(started.size(), 1u);
  EXPECT_NEAR(started[0].bx_m, 2.5, 1e-9);
  EXPECT_NEAR(started[0].by_m, 0.0, 1e-9);
}

TEST(CollisionMonitor, EndedAndStaleVehiclesAreIgnored)
{
  CollisionMonitor mon(0.0, 0.5);
  mon.update(car(1, 1, 1.0, 0.0, 0.0));
  auto ended = car(2, 1, 1.0, 1.0, 0.0);
  ended.state = wire::LayerState::STATE_END;
  mon.update(ended);
  mon.update(car(3, 1, 0.3, 0.0, 1.0));  // 0.7 s old at t = 1: stale
  EXPECT_TRUE(mon.check(1.0).empty());
  EXPECT_EQ(mon.on_road(), 1u);
  // 3 heard again (0.4 s old at t = 1): now it counts.
  mon.update(car(3, 2, 0.6, 0.0, 1.0));
  EXPECT_EQ(mon.check(1.0).size(), 1u);
  EXPECT_EQ(mon.on_road(), 2u);
  EXPECT_EQ(mon.max_on_road(), 2u);
}

TEST(CollisionMonitor, OlderSamplesAreIgnored)
{
  CollisionMonitor mon;
  mon.update(car(1, 1, 0.0, 0.0, 0.0));
  EXPECT_TRUE(mon.update(car(2, 5, 0.0, 10.0, 0.0)));
  // A reordered sample that would overlap, and a duplicate: both ignored.
  EXPECT_FALSE(mon.update(car(2, 4, 0.0, 2.0, 0.0)));
  EXPECT_FALSE(mon.update(car(2, 5, 0.0, 2.0, 0.0)));
  EXPECT_TRUE(mon.check(0.0).empty());
  EXPECT_TRUE(mon.update(car(2, 6, 0.0, 2.0, 0.0)));
  EXPECT_EQ(mon.check(0.0).size(), 1u);
}

TEST(CollisionMonitor, MarginGrowsTheFootprints)
{
  // Nose to tail 0.6 m apart (centres 4.6 m apart).
  for (const auto & [margin, expected] :
       std::vector<std::pair<double, std::size_t>>{{0.0, 0}, {0.25, 0}, {0.4, 1}}) {
    CollisionMonitor mon(margin);
    mon.update(car(1, 1, 0.0, 0.0, 0.0));
    mon.update(car(2, 1, 0.0, 4.6, 0.0));
    EXPECT_EQ(mon.check(0.0).size(), expected) << "margin " << margin;
  }
  // Side by side 0.3 m apart (centres 2.1 m apart across): touched by a 0.2 m margin.
  for (const auto & [margin, expected] :
       std::vector<std::pair<double, std::size_t>>{{0.0, 0}, {0.1, 0}, {0.2, 1}}) {
    CollisionMonitor mon(margin);
    mon.update(car(1, 1, 0.0, 0.0, 0.0));
    mon.update(car(2, 1, 0.0, 0.0, 2.1));
    EXPECT_EQ(mon.check(0.0).size(), expected) << "margin " << margin;
  }
}

TEST(CollisionMonitor, NeighbouringLanesDoNotCollide)
{
  // Two cars driving abreast in adjacent 3.5 m lanes, one slowly overtaking the other.
  CollisionMonitor mon(0.5, 0.5);
  for (int k = 0; k < 100; ++k) {
    const double t = 0.1 * k;
    mon.update(car(1, k + 1, t, 10.0 * t, 0.0, 0.0, 10.0));
    mon.update(car(2, k + 1, t, 11.0 * t - 3.0, 3.5, 0.0, 11.0));
    EXPECT_TRUE(mon.check(t + 0.05).empty()) << t;
  }
  EXPECT_TRUE(mon.collisions().empty());
}

TEST(CollisionMonitor, HeadingsAreRespected)
{
  // 2 heads north at x = 0: its body spans y in [y - 2, y + 2] and x in [-0.9, 0.9].
  // Car 1 heads east at the origin: y in [-0.9, 0.9].
  {
    CollisionMonitor mon;
    mon.update(car(1, 1, 0.0, 0.0, 0.0));
    mon.update(car(2, 1, 0.0, 0.0, 2.8, M_PI_2));  // rear at 0.8 < 0.9: 0.1 m overlap
    EXPECT_EQ(mon.check(0.0).size(), 1u);
  }
  {
    CollisionMonitor mon;
    mon.update(car(1, 1, 0.0, 0.0, 0.0));
    mon.update(car(2, 1, 0.0, 0.0, 3.0, M_PI_2));  // rear at 1.0: 0.1 m clear
    EXPECT_TRUE(mon.check(0.0).empty());
  }
  {
    // Beside car 1's nose (x in [-2, 2]): a north-headed car is 1.8 m wide along x, so at
    // x = 2.5 it spans [1.6, 3.4] and overlaps; at x = -3 it spans [-3.9, -2.1], 0.1 m clear.
    CollisionMonitor mon;
    mon.update(car(1, 1, 0.0, 0.0, 0.0));
    mon.update(car(2, 1, 0.0, 2.5, 0.0, M_PI_2));
    mon.update(car(3, 1, 0.0, -3.0, 0.0, M_PI_2));
    const auto started = mon.check(0.0);
    ASSERT_EQ(started.size(), 1u);
    EXPECT_EQ(started[0].a, 1u);
    EXPECT_EQ(started[0].b, 2u);
  }
}

TEST(CollisionMonitor, InvolvesAgentAndPairs)
{
  CollisionMonitor mon;
  auto a = car(1, 1, 0.0, 0.0, 0.0);
  auto b = car(2, 1, 0.0, 3.0, 0.0);
  auto c = car(3, 1, 0.0, 6.0, 0.0);
  a.kind = wire::VehicleKind::KIND_DYNAMIC_OBSTACLE;
  b.kind = wire::VehicleKind::KIND_DYNAMIC_OBSTACLE;
  mon.update(a);
  mon.update(b);
  mon.update(c);
  // 1-2 and 2-3 overlap by 1 m; 1-3 are 2 m apart.
  const auto started = mon.check(0.0);
  ASSERT_EQ(started.size(), 2u);
  for (const auto & col : started) {
    if (col.a == 1u) {
      EXPECT_EQ(col.b, 2u);
      EXPECT_FALSE(col.involves_agent);
    } else {
      EXPECT_EQ(col.a, 2u);
      EXPECT_EQ(col.b, 3u);
      EXPECT_TRUE(col.involves_agent);
    }
  }
  EXPECT_EQ(mon.on_road(), 3u);
}

}  // namespace
// Regression: with a margin, corner-to-corner contact must not be cut by the quick distance
// test (its bounding circles must be those of the grown rectangles).
TEST(CollisionMonitor, MarginCountsCornerContacts)
{
  observer::CollisionMonitor monitor(0.5);
  monitor.update(car(1, 1, 0.0, 0.0, 0.0));
  monitor.update(car(2, 1, 0.0, 4.99, 2.79));  // corners 0.99 m and 0.99 m apart, x and y
  EXPECT_EQ(monitor.check(0.0).size(), 1u);
}

// A parked box 2 m long, 2 m wide, centred at (x, y), axis-aligned.
kinematics::PlacedFootprint box(double x, double y)
{
  return {kinematics::Footprint{2.0, 2.0, 1.0}, x, y, 0.0};
}

// Static obstacles are tested on each state at its own stamp and along the way swept since
// the car's previous state: a car that jumps over a box between two states (0.5 s at 20 m/s)
// hit it, once, at the time it was there.
TEST(CollisionMonitor, StaticObstaclesAreTestedAlongTheWayBetweenTwoStates)
{
  observer::CollisionMonitor monitor;
  monitor.set_obstacles({box(5.0, 0.0)});
  monitor.update(car(1, 1, 0.0, -5.0, 0.0, 0.0, 20.0));
  EXPECT_TRUE(monitor.take_static_started().empty());
  monitor.update(car(1, 2, 0.5, 15.0, 0.0, 0.0, 20.0));  // both poses clear of the box
  const auto hits = monitor.take_static_started();
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].vehicle, 1u);
  EXPECT_EQ(hits[0].obstacle, 0u);
  EXPECT_GT(hits[0].t_s, 0.0);
  EXPECT_LT(hits[0].t_s, 0.5);
  EXPECT_NEAR(hits[0].x_m, 2.0, 0.3);  // the front (x + 2 m) first touches the box at x = 4
  EXPECT_TRUE(monitor.take_static_started().empty());
  EXPECT_EQ(monitor.static_collisions().size(), 1u);
}

// One collision while the contact lasts; another once the car has left it and comes back.
TEST(CollisionMonitor, OneStaticCollisionWhileTheContactLasts)
{
  observer::CollisionMonitor monitor;
  monitor.set_obstacles({box(5.0, 0.0)});
  monitor.update(car(1, 1, 0.0, 3.5, 0.0));
  monitor.update(car(1, 2, 0.1, 3.6, 0.0));
  monitor.update(car(1, 3, 0.2, 3.7, 0.0));
  EXPECT_EQ(monitor.take_static_started().size(), 1u);
  monitor.update(car(1, 4, 4.0, -10.0, 0.0));  // gone (after a silence: not swept)
  monitor.update(car(1, 5, 4.1, 3.5, 0.0));    // and back: swept from -10, touching at 1
  EXPECT_EQ(monitor.take_static_started().size(), 1u);
  EXPECT_EQ(monitor.static_collisions().size(), 2u);
}

// A stale state is not moved on: a car turning away from a box beside its way, whose last
// state (heading for the box at 8 m/s) is 0.4 s old, touches nothing (the straight-ahead
// extrapolation of that state would put it on the box). After a long silence the way is not
// swept (unknown), and an ended car touches nothing.
TEST(CollisionMonitor, StaticObstaclesAreNotHitByExtrapolationsOrAcrossSilences)
{
  observer::CollisionMonitor monitor;
  monitor.set_obstacles({box(5.0, -2.5)});
  monitor.update(car(1, 1, 0.0, 0.0, 0.0, -0.45, 8.0));
  monitor.check(0.4);
  monitor.update(car(1, 2, 0.5, 3.0, 0.0, 0.0, 8.0));
  monitor.check(0.5);
  EXPECT_TRUE(monitor.take_static_started().empty());
  monitor.update(car(2, 1, 0.0, -10.0, -2.5));
  monitor.update(car(2, 2, 3.0, 20.0, -2.5));  // 3 s later, beyond the box: not swept
  EXPECT_TRUE(monitor.take_static_started().empty());
  wire::VehicleState ended = car(3, 1, 0.0, 5.0, -2.5);
  ended.state = wire::LayerState::STATE_END;
  monitor.update(ended);
  EXPECT_TRUE(monitor.take_static_started().empty());
  EXPECT_TRUE(monitor.static_collisions().empty());
}

}  // namespace coopnav::observer::test
