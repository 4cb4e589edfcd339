#include "coopnav/locality/tiling.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace coopnav::locality
{

Tiling::Tiling(const map::BoundingBox & bbox, double tile_m)
: origin_(bbox.min), tile_m_(tile_m)
{
  if (!(tile_m > 0.0)) {
    throw std::invalid_argument("tile size must be > 0, got " + std::to_string(tile_m));
  }
  const core::Vec2 extent = bbox.max - bbox.min;
  columns_ = std::max(1, static_cast<int>(std::ceil(extent.x() / tile_m)));
  rows_ = std::max(1, static_cast<int>(std::ceil(extent.y() / tile_m)));
}

Tile Tiling::tile_of(const core::Vec2 & p) const
{
  const core::Vec2 d = (p - origin_) / tile_m_;
  return {std::clamp(static_cast<int>(std::floor(d.x())), 0, columns_ - 1),
          std::clamp(static_cast<int>(std::floor(d.y())), 0, rows_ - 1)};
}

double Tiling::distance2(const Tile & t, const core::Vec2 & p) const
{
  // Border tiles reach to infinity, as tile_of clamps there.
  const double x0 = t.i == 0 ? -INFINITY : origin_.x() + t.i * tile_m_;
  const double x1 = t.i == columns_ - 1 ? INFINITY : origin_.x() + (t.i + 1) * tile_m_;
  const double y0 = t.j == 0 ? -INFINITY : origin_.y() + t.j * tile_m_;
  const double y1 = t.j == rows_ - 1 ? INFINITY : origin_.y() + (t.j + 1) * tile_m_;
  const double dx = p.x() < x0 ? x0 - p.x() : (p.x() > x1 ? p.x() - x1 : 0.0);
  const double dy = p.y() < y0 ? y0 - p.y() : (p.y() > y1 ? p.y() - y1 : 0.0);
  return dx * dx + dy * dy;
}

std::vector<Tile> Tiling::tiles_near(const core::Vec2 & p, double r_m) const
{
  const Tile centre = tile_of(p);
  std::vector<Tile> out{centre};
  const Tile lo = tile_of(p - core::Vec2(r_m, r_m));
  const Tile hi = tile_of(p + core::Vec2(r_m, r_m));
  for (int i = lo.i; i <= hi.i; ++i) {
    for (int j = lo.j; j <= hi.j; ++j) {
      const Tile t{i, j};
      if (!(t == centre) && distance2(t, p) <= r_m * r_m) {
        out.push_back(t);
      }
    }
  }
  return out;
}

std::set<Tile> Tiling::tiles_along(const std::vector<core::Vec2> & points, double r_m) const
{
  std::set<Tile> out;
  for (std::size_t k = 0; k < points.size(); ++k) {
    // Densify so that no stretch of the polyline is skipped between two samples.
    const core::Vec2 a = points[k];
    const core::Vec2 b = k + 1 < points.size() ? points[k + 1] : a;
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.25 * tile_m_))));
    for (int n = 0; n < steps; ++n) {
      for (const auto & t : tiles_near(a + (b - a) * (static_cast<double>(n) / steps), r_m)) {
        out.insert(t);
      }
    }
  }
  return out;
}

std::string Tiling::partition(const Tile & t)
{
  return "tile_" + std::to_string(t.i) + "_" + std::to_string(t.j);
}

std::vector<std::string> Tiling::partitions(const std::vector<Tile> & tiles)
{
  std::vector<std::string> out;
  out.reserve(tiles.size());
  for (const auto & t : tiles) {
    out.push_back(partition(t));
  }
  return out;
}

std::vector<std::string> Tiling::partitions(const std::set<Tile> & tiles)
{
  return partitions(std::vector<Tile>(tiles.begin(), tiles.end()));
}

Neighbourhood::Neighbourhood(const Tiling & tiling, double hearing_m)
: tiling_(tiling), hearing_m_(hearing_m)
{
}

bool Neighbourhood::update(const core::Vec2 & p)
{
  if (!tiles_.empty()) {
    bool covered = true;
    for (const auto & t : tiling_.tiles_near(p, hearing_m_)) {
      covered = covered && tiles_.count(t) != 0;
    }
    const auto wide = tiling_.tiles_near(p, hearing_m_ + 0.5 * tiling_.tile_m());
    const std::set<Tile> allowed(wide.begin(), wide.end());
    bool tight = true;
    for (const auto & t : tiles_) {
      tight = tight && allowed.count(t) != 0;
    }
    if (covered && tight) {
      return false;
    }
  }
  const auto next = tiling_.tiles_near(p, hearing_m_ + 0.25 * tiling_.tile_m());
  std::set<Tile> fresh(next.begin(), next.end());
  const bool changed = fresh != tiles_;
  tiles_ = std::move(fresh);
  return changed;
}

std::set<Tile> road_tiles(const map::CityMap & city, const Tiling & tiling, double margin_m)
{
  std::set<Tile> out;
  for (const auto & e : city.gg().edges()) {
    const auto & sub =
      tiling.tiles_along({city.gg().node(e.from).position, city.gg().node(e.to).position}, margin_m);
    out.insert(sub.begin(), sub.end());
  }
  for (const auto & n : city.tg().nodes()) {
    for (const auto & t : tiling.tiles_near(n.position, n.radius_m + margin_m)) {
      out.insert(t);
    }
  }
  return out;
}

}  // namespace coopnav::locality
