// Tiles as DDS partitions: the locality rule (a reader of the tiles near p hears every
// publisher within hearing_m of p), the clamping at the border, the neighbourhood hysteresis,
// and that road_tiles covers every lane of a city.
#include <gtest/gtest.h>

#include <random>

#include "coopnav/locality/tiling.hpp"

namespace coopnav::locality
{
namespace
{

map::BoundingBox box(double x0, double y0, double x1, double y1)
{
  map::BoundingBox b;
  b.min = {x0, y0};
  b.max = {x1, y1};
  return b;
}

TEST(Tiling, TilesCoverTheBoxAndClampOutside)
{
  const Tiling t(box(-100, -50, 300, 150), 100.0);
  EXPECT_EQ(t.columns(), 4);
  EXPECT_EQ(t.rows(), 2);
  EXPECT_EQ(t.tile_of({-100, -50}), (Tile{0, 0}));
  EXPECT_EQ(t.tile_of({-0.01, 49.99}), (Tile{0, 0}));
  EXPECT_EQ(t.tile_of({0.0, 50.0}), (Tile{1, 1}));
  EXPECT_EQ(t.tile_of({299.9, 149.9}), (Tile{3, 1}));
  EXPECT_EQ(t.tile_of({1e6, -1e6}), (Tile{3, 0}));
  EXPECT_EQ(Tiling::partition({3, 1}), "tile_3_1");
  EXPECT_THROW(Tiling(box(0, 0, 1, 1), 0.0), std::invalid_argument);
}

TEST(Tiling, AReaderOfTheTilesNearPHearsEveryPublisherWithinTheRadius)
{
  const Tiling t(box(0, 0, 1000, 700), 120.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(-50, 1050), y(-50, 750), r(10, 300);
  int heard_far = 0;
  for (int k = 0; k < 20000; ++k) {
    const core::Vec2 p{x(rng), y(rng)};
    const core::Vec2 q{x(rng), y(rng)};
    const double radius = r(rng);
    const auto near = t.tiles_near(p, radius);
    ASSERT_EQ(near.front(), t.tile_of(p));
    const bool heard = std::find(near.begin(), near.end(), t.tile_of(q)) != near.end();
    if ((q - p).norm() <= radius) {
      ASSERT_TRUE(heard) << "p " << p.transpose() << " q " << q.transpose() << " r " << radius;
    } else if (heard) {
      ++heard_far;
    }
  }
  // Tiles are coarse: some publishers beyond the radius are heard too, but not most.
  EXPECT_GT(heard_far, 0);
  EXPECT_LT(heard_far, 20000 / 2);
}

TEST(Tiling, NeighbourhoodChangesOnlyWhenItMustAndAlwaysCoversTheDisc)
{
  const Tiling t(box(0, 0, 2000, 2000), 200.0);
  Neighbourhood hood(t, 150.0);
  EXPECT_TRUE(hood.update({100, 100}));
  int changes = 0;
  // Drive 1.8 km east, zig-zagging across the border y = 200 every 10 m.
  for (double x = 100; x <= 1900; x += 1.0) {
    const core::Vec2 p{x, 200.0 + ((static_cast<int>(x) / 10) % 2 ? 2.0 : -2.0)};
    changes += hood.update(p) ? 1 : 0;
    for (const auto & tile : t.tiles_near(p, 150.0)) {
      ASSERT_EQ(hood.tiles().count(tile), 1u) << "x " << x;
    }
    const auto wide = t.tiles_near(p, 250.0);
    for (const auto & tile : hood.tiles()) {
      ASSERT_NE(std::find(wide.begin(), wide.end(), tile), wide.end()) << "x " << x;
    }
  }
  // A change about every tile (9 tiles crossed), never every step on the border.
  EXPECT_GE(changes, 5);
  EXPECT_LE(changes, 20);
}

TEST(Tiling, RoadTilesCoverEveryLaneOfTheGridCity)
{
  map::GridParams g;
  g.rows = 3;
  g.cols = 5;
  const auto city = map::make_grid_city(g);
  const Tiling t(city.bbox(), 60.0);
  const auto roads = road_tiles(city, t, 5.0);
  for (const auto & e : city.gg().edges()) {
    const core::Vec2 a = city.gg().node(e.from).position;
    const core::Vec2 b = city.gg().node(e.to).position;
    for (double u = 0.0; u <= 1.0; u += 0.05) {
      ASSERT_EQ(roads.count(t.tile_of(a + u * (b - a))), 1u);
    }
  }
  EXPECT_LE(roads.size(), static_cast<std::size_t>(t.columns() * t.rows()));
}

}  // namespace
}  // namespace coopnav::locality
