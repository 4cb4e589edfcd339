// Non-return point (eq. 5.33) and arrival windows.
#include <cmath>

#include <gtest/gtest.h>

#include "coopnav/conflict/conflict.hpp"

namespace coopnav::conflict::test
{
namespace
{

TEST(ConflictWindows, NonReturnPoint)
{
  EXPECT_DOUBLE_EQ(non_return_point(100.0, 10.0, 2.0), 75.0);
  EXPECT_DOUBLE_EQ(non_return_point(100.0, 0.0, 2.0), 100.0);
  // A vehicle braking at a_max from nrp stops exactly at x1.
  const double v = 13.9, a = 3.0, x1 = 80.0;
  const double nrp = non_return_point(x1, v, a);
  EXPECT_NEAR(nrp + v * v / (2 * a), x1, 1e-12);
}

TEST(ConflictWindows, OccupancyWindowAtConstantSpeed)
{
  const TimeWindow w = occupancy_window(0.0, 10.0, 50.0, 60.0, 100.0);
  EXPECT_DOUBLE_EQ(w.enter_s, 105.0);
  EXPECT_DOUBLE_EQ(w.exit_s, 106.0);
  EXPECT_FALSE(w.empty());
  const TimeWindow inside = occupancy_window(55.0, 10.0, 50.0, 60.0);
  EXPECT_DOUBLE_EQ(inside.enter_s, 0.0);
  EXPECT_DOUBLE_EQ(inside.exit_s, 0.5);
  EXPECT_TRUE(occupancy_window(61.0, 10.0, 50.0, 60.0).empty());  // passed
  EXPECT_TRUE(occupancy_window(10.0, 0.0, 50.0, 60.0).empty());   // stopped before
  EXPECT_TRUE(std::isinf(occupancy_window(55.0, 0.0, 50.0, 60.0).exit_s));  // stopped inside
}

TEST(ConflictWindows, ArrivalWindowAndOverlap)
{
  const TimeWindow a = arrival_window(0.0, 5.0, 10.0, 50.0, 60.0);
  EXPECT_DOUBLE_EQ(a.enter_s, 5.0);
  EXPECT_DOUBLE_EQ(a.exit_s, 12.0);
  const TimeWindow b{11.0, 20.0};
  EXPECT_TRUE(windows_overlap(a, b));
  EXPECT_DOUBLE_EQ(window_overlap_s(a, b), 1.0);
  const TimeWindow c{13.0, 20.0};
  EXPECT_FALSE(windows_overlap(a, c));
  EXPECT_TRUE(windows_overlap(a, c, 0.6));  // 1 s gap, closed by 0.6 s margin on each
  EXPECT_DOUBLE_EQ(window_overlap_s(a, c), 0.0);
  EXPECT_FALSE(windows_overlap(a, TimeWindow{INFINITY, INFINITY}));
  EXPECT_TRUE(std::isinf(arrival_window(0.0, 0.0, 10.0, 50.0, 60.0).exit_s));
}

}  // namespace
}  // namespace coopnav::conflict::test
