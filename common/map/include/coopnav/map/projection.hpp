#ifndef COOPNAV__MAP__PROJECTION_HPP_
#define COOPNAV__MAP__PROJECTION_HPP_

#include "coopnav/core/types.hpp"

namespace coopnav::map
{

/// Local metric frame tangent to the Earth at an origin (equirectangular: x east, y north).
///
/// For city extracts of a few km the distortion is below 0.1 % of the extent, well under a
/// lane width, and the mapping is exact to invert, so exports round-trip.
class LocalProjection
{
public:
  LocalProjection() = default;
  LocalProjection(double origin_lat_deg, double origin_lon_deg);

  core::Vec2 to_local(double lat_deg, double lon_deg) const;
  /// Inverse of to_local: returns (lat_deg, lon_deg) as (x, y) of the vector.
  core::Vec2 to_lat_lon(const core::Vec2 & p) const;

  double origin_lat_deg() const { return lat0_deg_; }
  double origin_lon_deg() const { return lon0_deg_; }

private:
  double lat0_deg_{0.0};
  double lon0_deg_{0.0};
  double cos_lat0_{1.0};
};

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__PROJECTION_HPP_
