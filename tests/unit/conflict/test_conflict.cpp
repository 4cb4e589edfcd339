// Conflict geometry (thesis §5.3.2): hand-built crossroads and grid-city itineraries.
#include <cmath>

#include <gtest/gtest.h>

#include "coopnav/conflict/conflict.hpp"
#include "coopnav/core/angles.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/map/itinerary.hpp"

namespace coopnav::conflict::test
{
namespace
{

using map::Itinerary;
constexpr double kL = 4.5;

// A straight 100 m itinerary through the origin with heading `heading_rad`, passing crossroad
// 7 between s = 45 and s = 55 (the origin is at s = 50).
Itinerary straight_through_origin(double heading_rad, std::uint32_t in_edge, std::uint32_t out_edge)
{
  const core::Vec2 d(std::cos(heading_rad), std::sin(heading_rad));
  Itinerary::CrossroadPass pass;
  pass.node = 7;
  pass.entry_s_m = 45.0;
  pass.exit_s_m = 55.0;
  pass.s_m = 50.0;
  pass.in_edge = in_edge;
  pass.out_edge = out_edge;
  return Itinerary::from_polyline({-50.0 * d, -5.0 * d, 5.0 * d, 50.0 * d}, 3.5, {pass});
}

TEST(ConflictGeometry, RightAngleGivesMfdTwoL)
{
  const auto a = straight_through_origin(0.0, 1, 2);
  const auto b = straight_through_origin(0.5 * core::kPi, 3, 4);
  const auto regions = find_conflicts(a, b, kL);
  ASSERT_EQ(regions.size(), 1u);
  const auto & r = regions[0];
  EXPECT_EQ(r.kind, ConflictKind::Crossing);
  EXPECT_EQ(r.crossroad, 7u);
  EXPECT_NEAR(r.alpha_rad, 0.5 * core::kPi, 1e-12);
  EXPECT_NEAR(r.mfd_ab_m, 2.0 * kL, 1e-9);
  EXPECT_NEAR(r.mfd_ba_m, 2.0 * kL, 1e-9);
  // Centred on the crossing point, s = 50 on both.
  EXPECT_NEAR(r.a_x1_m, 50.0 - kL, 1e-9);
  EXPECT_NEAR(r.a_x2_m, 50.0 + kL, 1e-9);
  EXPECT_NEAR(r.b_x1_m, 50.0 - kL, 1e-9);
  EXPECT_NEAR(r.b_x2_m, 50.0 + kL, 1e-9);
  EXPECT_NEAR(max_forbidden_distance(core::deg_to_rad(90.0), kL), 2.0 * kL, 1e-12);
}

TEST(ConflictGeometry, OtherAnglesMatchTheFormula)
{
  for (const double deg : {25.0, 30.0, 45.0, 60.0, 75.0, 105.0, 120.0, 135.0, 150.0}) {
    const double folded = core::deg_to_rad(deg > 90.0 ? 180.0 - deg : deg);
    const double expected = 2 * kL / std::tan(folded) + 2 * kL / std::sin(folded);
    EXPECT_NEAR(max_forbidden_distance(core::deg_to_rad(deg), kL), expected, 1e-9) << deg;
    const auto a = straight_through_origin(0.3, 1, 2);
    const auto b = straight_through_origin(0.3 + core::deg_to_rad(deg), 3, 4);
    const auto regions = find_conflicts(a, b, kL);
    ASSERT_EQ(regions.size(), 1u) << deg;
    const auto & r = regions[0];
    EXPECT_EQ(r.kind, ConflictKind::Crossing) << deg;
    EXPECT_NEAR(r.alpha_rad, folded, 1e-9) << deg;
    EXPECT_NEAR(r.mfd_ab_m, expected, 1e-9) << deg;
    EXPECT_NEAR(r.a_x1_m, std::max(0.0, 50.0 - 0.5 * expected), 1e-6) << deg;
    EXPECT_NEAR(r.b_x2_m, std::min(100.0, 50.0 + 0.5 * expected), 1e-6) << deg;
    // FTI(a, b) = MFD(b, a) / V_b.
    EXPECT_NEAR(forbidden_time_interval(r.mfd_ba_m, 10.0), expected / 10.0, 1e-9);
  }
  // The fold: 180 - alpha above 90 degrees.
  EXPECT_NEAR(fold_crossing_angle(core::deg_to_rad(150.0)), core::deg_to_rad(30.0), 1e-12);
  EXPECT_NEAR(fold_crossing_angle(core::deg_to_rad(-60.0)), core::deg_to_rad(60.0), 1e-12);
  EXPECT_TRUE(std::isinf(max_forbidden_distance(0.0, kL)));
}

TEST(ConflictGeometry, SmallAnglesAreBoundedMergeOrHeadOn)
{
  // 10 degrees: the formula would give ~22 L; treated as a merge bounded by the turn +- L.
  const auto a = straight_through_origin(0.0, 1, 2);
  const auto merge = find_conflicts(a, straight_through_origin(core::deg_to_rad(10.0), 3, 4), kL);
  ASSERT_EQ(merge.size(), 1u);
  EXPECT_EQ(merge[0].kind, ConflictKind::Merge);
  EXPECT_NEAR(merge[0].a_x1_m, 45.0 - kL, 1e-9);
  EXPECT_NEAR(merge[0].a_x2_m, 55.0 + kL, 1e-9);
  EXPECT_NEAR(merge[0].mfd_ab_m, 10.0 + 2 * kL, 1e-9);
  // 175 degrees: nearly head-on through the crossroad.
  const auto head_on =
    find_conflicts(a, straight_through_origin(core::deg_to_rad(175.0), 3, 4), kL);
  ASSERT_EQ(head_on.size(), 1u);
  EXPECT_EQ(head_on[0].kind, ConflictKind::Opposite);
  EXPECT_NEAR(head_on[0].b_x2_m, 55.0 + kL, 1e-9);
}

TEST(ConflictGeometry, SharedInOrOutLaneIsAMerge)
{
  const auto a = straight_through_origin(0.0, 1, 2);
  const auto join = find_conflicts(a, straight_through_origin(1.0, 3, 2), kL);  // same out-lane
  ASSERT_EQ(join.size(), 1u);
  EXPECT_EQ(join[0].kind, ConflictKind::Merge);
  EXPECT_NEAR(join[0].a_x1_m, 45.0, 1e-9);
  EXPECT_NEAR(join[0].a_x2_m, 55.0 + kL, 1e-9);
  const auto split = find_conflicts(a, straight_through_origin(1.0, 1, 4), kL);  // same in-lane
  ASSERT_EQ(split.size(), 1u);
  EXPECT_EQ(split[0].kind, ConflictKind::Merge);
  EXPECT_NEAR(split[0].a_x1_m, 45.0 - kL, 1e-9);
  EXPECT_NEAR(split[0].a_x2_m, 55.0, 1e-9);
}

TEST(ConflictGeometry, DifferentCrossroadsDoNotConflict)
{
  const auto a = straight_through_origin(0.0, 1, 2);
  auto b = straight_through_origin(0.5 * core::kPi, 3, 4);
  auto passes = b.crossroads();
  passes[0].node = 8;  // e.g. a bridge: same place, no shared crossroad
  b = Itinerary::from_polyline(b.points(), 3.5, passes);
  EXPECT_TRUE(find_conflicts(a, b, kL).empty());
}

// Grid city: node id = row * 3 + col at (100 col, 100 row).
class ConflictOnGrid : public ::testing::Test
{
protected:
  ConflictOnGrid() : city_(map::load_city("grid:3x3")) {}

  Itinerary through(const std::vector<std::uint32_t> & nodes) const
  {
    map::Route r;
    r.nodes = nodes;
    for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
      for (const auto e : city_.tg().node(nodes[i]).out_edges) {
        if (city_.tg().edge(e).to == nodes[i + 1]) {
          r.edges.push_back(e);
          break;
        }
      }
    }
    return Itinerary(city_, r);
  }

  map::CityMap city_;
};

TEST_F(ConflictOnGrid, SameLaneIsSameDirectionNotCrossing)
{
  const auto a = through({0, 1, 2});
  const auto b = through({0, 1, 2});
  const auto regions = find_conflicts(a, b, kL);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_EQ(regions[0].kind, ConflictKind::SameDirection);
  EXPECT_DOUBLE_EQ(regions[0].a_x1_m, 0.0);
  EXPECT_DOUBLE_EQ(regions[0].a_x2_m, a.length_m());
  EXPECT_DOUBLE_EQ(regions[0].b_x2_m, b.length_m());
  // Partly shared: b joins at crossroad 1 from the south and follows a's lane to 2.
  const auto c = through({4, 1, 2});
  const auto partial = find_conflicts(a, c, kL);
  ASSERT_EQ(partial.size(), 2u);
  EXPECT_EQ(partial[0].kind, ConflictKind::Merge);  // joining the same out-lane at 1
  EXPECT_EQ(partial[0].crossroad, 1u);
  EXPECT_EQ(partial[1].kind, ConflictKind::SameDirection);
  EXPECT_NEAR(partial[1].a_x1_m, a.crossroads()[0].exit_s_m, 1e-9);
  EXPECT_NEAR(partial[1].b_x1_m, c.crossroads()[0].exit_s_m, 1e-9);
}

TEST_F(ConflictOnGrid, OppositeDirectionsOnATwoWayStreet)
{
  const auto a = through({0, 1, 2});
  const auto b = through({2, 1, 0});
  const auto regions = find_conflicts(a, b, kL);
  ASSERT_EQ(regions.size(), 1u);  // straight opposite connectors at 1 do not cross
  EXPECT_EQ(regions[0].kind, ConflictKind::Opposite);
  EXPECT_DOUBLE_EQ(regions[0].a_x1_m, 0.0);
  EXPECT_DOUBLE_EQ(regions[0].a_x2_m, a.length_m());
  EXPECT_DOUBLE_EQ(regions[0].b_x1_m, 0.0);
  EXPECT_DOUBLE_EQ(regions[0].b_x2_m, b.length_m());
}

TEST_F(ConflictOnGrid, CrossingAtTheCentre)
{
  const auto a = through({3, 4, 5});  // west -> east
  const auto b = through({1, 4, 7});  // south -> north
  const auto regions = find_conflicts(a, b, kL);
  ASSERT_EQ(regions.size(), 1u);
  const auto & r = regions[0];
  EXPECT_EQ(r.kind, ConflictKind::Crossing);
  EXPECT_EQ(r.crossroad, 4u);
  EXPECT_NEAR(r.alpha_rad, 0.5 * core::kPi, 1e-9);
  EXPECT_NEAR(r.a_x2_m - r.a_x1_m, 2 * kL, 1e-9);
  // The lanes cross at (101.75, 98.25): a's lane is 1.75 m south, b's 1.75 m east of the centre.
  const core::Vec2 pa = a.position(0.5 * (r.a_x1_m + r.a_x2_m));
  const core::Vec2 pb = b.position(0.5 * (r.b_x1_m + r.b_x2_m));
  EXPECT_TRUE(pa.isApprox(core::Vec2(101.75, 98.25), 1e-9));
  EXPECT_TRUE(pb.isApprox(core::Vec2(101.75, 98.25), 1e-9));
}

TEST_F(ConflictOnGrid, LeftTurnAgainstOncomingTraffic)
{
  const auto a = through({1, 4, 3});  // from the south, turning left to the west
  const auto b = through({7, 4, 1});  // from the north, straight south
  const auto regions = find_conflicts(a, b, kL);
  // Crossing at 4, then sharing the street 4-1? No: a leaves westwards. Only the crossing.
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_EQ(regions[0].kind, ConflictKind::Opposite);  // street 1-4 driven both ways
  EXPECT_EQ(regions[1].kind, ConflictKind::Crossing);
  EXPECT_NEAR(regions[1].alpha_rad, 0.25 * core::kPi, 1e-9);
  EXPECT_NEAR(regions[1].mfd_ab_m, max_forbidden_distance(0.25 * core::kPi, kL), 1e-9);
}

TEST_F(ConflictOnGrid, RightTurnsFromOppositeSidesDoNotConflict)
{
  const auto a = through({1, 4, 5});  // south, turning right? (south -> east is right)
  const auto b = through({7, 4, 3});  // north -> west is right too
  EXPECT_TRUE(find_conflicts(a, b, kL).empty());
}

}  // namespace
}  // namespace coopnav::conflict::test
