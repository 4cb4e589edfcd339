#ifndef COOPNAV__SENSING__RANGE_SENSOR_HPP_
#define COOPNAV__SENSING__RANGE_SENSOR_HPP_

#include <random>
#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/kinematics/footprint.hpp"

namespace coopnav::sensing
{

/// An oriented rectangle of the ground truth (a parked car, a box, another vehicle's body):
/// the same type as a vehicle footprint, so one overlap test serves every collision check.
using Shape = kinematics::PlacedFootprint;

/// A box of length x width centred at `centre` with heading `heading_rad`.
Shape box(const core::Vec2 & centre, double heading_rad, double length_m, double width_m);

/// Tuning of the simulated sensor. YAML keys `sensor.*` (same names).
struct RangeSensorParams
{
  double range_m{30.0};         ///< longest measured distance; beyond: no return
  int rays{121};                ///< evenly spread over the field of view, both ends included
  double fov_rad{2.0944};       ///< field of view centred on the heading (120 deg)
  double noise_sd_m{0.02};      ///< Gaussian range noise of a return
  double rate_hz{10.0};         ///< scans per simulated second (the caller paces them)
};

/// One planar scan: for ray k, the direction heading + angles[k] from origin, the measured
/// range, and whether it hit something (else ranges[k] = range_m and the ray saw free space).
struct Scan
{
  core::Vec2 origin{core::Vec2::Zero()};
  double heading_rad{0.0};
  double range_m{0.0};
  std::vector<double> angles_rad;
  std::vector<double> ranges_m;
  std::vector<bool> hit;
};

/// \brief Planar range sensor by exact ray casting against oriented rectangles.
/// Deterministic for a given RNG state; only the noise draws from it.
class RangeSensor
{
public:
  explicit RangeSensor(RangeSensorParams params = {});

  Scan scan(const core::Vec2 & origin, double heading_rad, const std::vector<Shape> & world,
            std::mt19937 & rng) const;

  const RangeSensorParams & params() const { return params_; }

private:
  RangeSensorParams params_;
};

/// Distance along the ray origin + t dir (|dir| = 1) to the first point of `shape`, or
/// +infinity when it misses; 0 when the origin is inside.
double ray_distance(const core::Vec2 & origin, const core::Vec2 & dir, const Shape & shape);

}  // namespace coopnav::sensing

#endif  // COOPNAV__SENSING__RANGE_SENSOR_HPP_
