// The OctoMap grid fed by simulated scans: a box seen is occupied where its face is and free
// in front of it; a footprint overlapping it is blocked, one beside it is not; the first
// blocked sample of a trajectory through it; a box that went away is cleared by new scans;
// unknown space does not block; pruning bounds the memory.
#include <gtest/gtest.h>

#include "coopnav/occupancy/occupancy_grid.hpp"

namespace coopnav::occupancy
{
namespace
{

sensing::RangeSensor sensor()
{
  sensing::RangeSensorParams p;
  p.rays = 181;
  p.fov_rad = 2.0;
  p.noise_sd_m = 0.02;
  p.range_m = 30.0;
  return sensing::RangeSensor(p);
}

// A box on the right lane of a straight road along +x: x in [20, 24], y in [-3.0, 0.0].
const sensing::Shape kBox = sensing::box({22.0, -1.5}, 0.0, 4.0, 3.0);

OccupancyGrid seen(const std::vector<sensing::Shape> & world, int scans = 3)
{
  OccupancyGrid grid;
  std::mt19937 rng(5);
  for (int k = 0; k < scans; ++k) {
    grid.insert(sensor().scan({2.0 + k, -1.75}, 0.0, world, rng));
  }
  return grid;
}

TEST(OccupancyGrid, TheFaceOfASeenBoxIsOccupiedAndTheRoadBeforeItFree)
{
  const OccupancyGrid grid = seen({kBox});
  EXPECT_TRUE(grid.occupied({20.05, -1.5}));
  EXPECT_FALSE(grid.occupied({12.0, -1.5}));
  EXPECT_FALSE(grid.occupied({20.05, 3.0}));  // no box there
  EXPECT_GT(grid.occupied_cells(), 5u);
}

TEST(OccupancyGrid, FootprintsOverlappingTheBoxAreBlockedOthersNot)
{
  const OccupancyGrid grid = seen({kBox});
  const kinematics::Footprint car{4.0, 1.8, 0.8};
  EXPECT_TRUE(grid.blocked({car, 17.5, -1.75, 0.0}, 0.0));   // front bumper at 20.7
  EXPECT_FALSE(grid.blocked({car, 14.0, -1.75, 0.0}, 0.0));  // front at 17.2
  EXPECT_FALSE(grid.blocked({car, 17.5, 1.75, 0.0}, 0.0));   // left lane beside the box
  EXPECT_TRUE(grid.blocked({car, 15.5, -1.75, 0.0}, 1.5));   // 0.3 m short, margin 1.5 m
  // A straight trajectory along the right lane hits it at the sample whose front reaches 20.
  kinematics::Trajectory t;
  for (int k = 0; k <= 30; ++k) {
    kinematics::TrajectorySample s;
    s.t_s = 0.1 * k;
    s.state.x_m = 5.0 + 0.5 * k;
    s.state.y_m = -1.75;
    t.push_back(s);
  }
  const auto first = grid.first_blocked(t, car, 0.0);
  ASSERT_TRUE(first.has_value());
  const double front = t[*first].state.x_m + 3.2;
  EXPECT_GE(front, 20.0 - 0.2);
  EXPECT_LE(front, 20.0 + 0.5 + 0.2);
}

TEST(OccupancyGrid, ABoxThatWentAwayIsClearedByNewScans)
{
  OccupancyGrid grid = seen({kBox});
  ASSERT_TRUE(grid.occupied({20.05, -1.5}));
  std::mt19937 rng(9);
  // Three hits at p = 0.7 put the face at log-odds 3 x 0.85; each miss at 0.4 takes 0.41 off,
  // so seven scans of the empty road make it free again: ten leave room.
  for (int k = 0; k < 10; ++k) {
    grid.insert(sensor().scan({5.0, -1.75}, 0.0, {}, rng));
  }
  EXPECT_FALSE(grid.occupied({20.05, -1.5}));
  const kinematics::Footprint car{4.0, 1.8, 0.8};
  EXPECT_FALSE(grid.blocked({car, 17.5, -1.75, 0.0}, 0.0));
}

TEST(OccupancyGrid, UnknownSpaceDoesNotBlockAndPruningForgetsFarCells)
{
  OccupancyGrid grid = seen({kBox});
  const kinematics::Footprint car{4.0, 1.8, 0.8};
  EXPECT_FALSE(grid.blocked({car, -40.0, 0.0, 0.0}, 0.0));  // never seen
  const std::size_t cells = grid.occupied_cells();
  grid.prune_far({22.0, -1.5}, 10.0);  // the box is near: kept
  EXPECT_EQ(grid.occupied_cells(), cells);
  EXPECT_TRUE(grid.occupied({20.05, -1.5}));
  grid.prune_far({100.0, 0.0}, 50.0);
  EXPECT_EQ(grid.occupied_cells(), 0u);
  EXPECT_FALSE(grid.occupied({20.05, -1.5}));
}

}  // namespace
}  // namespace coopnav::occupancy
