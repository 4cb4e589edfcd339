#ifndef COOPNAV__LOCALITY__TILING_HPP_
#define COOPNAV__LOCALITY__TILING_HPP_

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/map/city_map.hpp"

namespace coopnav::locality
{

/// One tile of the grid: column i (x), row j (y), both from 0.
struct Tile
{
  int i{0};
  int j{0};
  bool operator<(const Tile & o) const { return i != o.i ? i < o.i : j < o.j; }
  bool operator==(const Tile & o) const { return i == o.i && j == o.j; }
};

/// \brief The city's bounding box cut into square tiles of side tile_m, each named as a DDS
/// partition. Every process derives the same tiling from the same map and tile size, so the
/// names agree without any exchange.
///
/// Locality rule the processes rely on: a vehicle publishes its state into the tile it is in,
/// and reads every tile that meets the disc of radius hearing_m around it, so it hears
/// everybody within hearing_m (tile_of(q) contains q, hence meets the disc when |q - p| <=
/// hearing_m). Positions outside the box are clamped to the border tiles.
class Tiling
{
public:
  /// \throws std::invalid_argument if tile_m <= 0.
  Tiling(const map::BoundingBox & bbox, double tile_m);

  Tile tile_of(const core::Vec2 & p) const;
  /// Tiles meeting the disc of radius r around p (the tile of p first).
  std::vector<Tile> tiles_near(const core::Vec2 & p, double r_m) const;
  /// Tiles meeting the r-neighbourhood of a polyline (points no further apart than tile_m).
  std::set<Tile> tiles_along(const std::vector<core::Vec2> & points, double r_m) const;

  static std::string partition(const Tile & t);
  /// The DDS partition expression that matches every tile's partition (both vendors match
  /// partition names with fnmatch-style wildcards). One name instead of one per tile keeps a
  /// reader's discovery announcement small: with the 232 tile names of Krems it was 3.7 KB, sent
  /// in 3 fragments, and Cyclone 0.10 repairs a lost fragment of a retransmitted sample slowly.
  static std::string all_tiles() { return "tile_*"; }
  static std::vector<std::string> partitions(const std::vector<Tile> & tiles);
  static std::vector<std::string> partitions(const std::set<Tile> & tiles);

  int columns() const { return columns_; }
  int rows() const { return rows_; }
  double tile_m() const { return tile_m_; }

private:
  /// Squared distance from p to the rectangle of tile t.
  double distance2(const Tile & t, const core::Vec2 & p) const;

  core::Vec2 origin_;
  double tile_m_;
  int columns_;
  int rows_;
};

/// \brief The tiles a moving process reads: every tile meeting the disc of radius hearing_m
/// around it, with hysteresis so that a car driving along a tile border does not re-subscribe
/// at every step. The set is replaced only when it no longer covers the disc, or holds a tile
/// further than hearing_m + tile_m / 2; the new set is the disc of hearing_m + tile_m / 4.
class Neighbourhood
{
public:
  Neighbourhood(const Tiling & tiling, double hearing_m);
  /// \return true if the set of tiles changed.
  bool update(const core::Vec2 & p);
  const std::set<Tile> & tiles() const { return tiles_; }
  std::vector<std::string> partitions() const { return Tiling::partitions(tiles_); }

private:
  const Tiling & tiling_;
  double hearing_m_;
  std::set<Tile> tiles_;
};

/// Every tile that holds a piece of lane or crossroad of the city (within `margin_m`): what a
/// reader of the whole fleet (the observer) subscribes to.
std::set<Tile> road_tiles(const map::CityMap & city, const Tiling & tiling, double margin_m);

}  // namespace coopnav::locality

#endif  // COOPNAV__LOCALITY__TILING_HPP_
