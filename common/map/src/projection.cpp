#include "coopnav/map/projection.hpp"

#include <cmath>

#include "coopnav/core/angles.hpp"

namespace coopnav::map
{
namespace
{
constexpr double kEarthRadiusM = 6371008.8;  // IUGG mean radius
}

LocalProjection::LocalProjection(double origin_lat_deg, double origin_lon_deg)
: lat0_deg_(origin_lat_deg),
  lon0_deg_(origin_lon_deg),
  cos_lat0_(std::cos(core::deg_to_rad(origin_lat_deg)))
{
}

core::Vec2 LocalProjection::to_local(double lat_deg, double lon_deg) const
{
  return {kEarthRadiusM * cos_lat0_ * core::deg_to_rad(lon_deg - lon0_deg_),
          kEarthRadiusM * core::deg_to_rad(lat_deg - lat0_deg_)};
}

core::Vec2 LocalProjection::to_lat_lon(const core::Vec2 & p) const
{
  return {lat0_deg_ + core::rad_to_deg(p.y() / kEarthRadiusM),
          lon0_deg_ + core::rad_to_deg(p.x() / (kEarthRadiusM * cos_lat0_))};
}

}  // namespace coopnav::map
