#ifndef COOPNAV__KINEMATICS__FOOTPRINT_HPP_
#define COOPNAV__KINEMATICS__FOOTPRINT_HPP_

#include <array>

#include "coopnav/core/types.hpp"
#include "coopnav/kinematics/car_params.hpp"

namespace coopnav::kinematics
{

/// \brief Body of the car as an oriented rectangle around the rear-axle reference point.
///
/// The rectangle spans [-rear_axle_offset, length - rear_axle_offset] along the heading and
/// [-width/2, width/2] across it.
struct Footprint
{
  double length_m{4.0};
  double width_m{1.8};
  double rear_axle_offset_m{0.8};

  static Footprint from(const CarParams & car)
  {
    return {car.length_m, car.width_m, car.rear_axle_offset_m};
  }

  /// Corners counter-clockwise from rear-right, in the map frame, for a rear axle at
  /// (x_m, y_m) with heading theta_rad.
  std::array<core::Vec2, 4> corners(double x_m, double y_m, double theta_rad) const;

  /// Centre of the rectangle in the map frame.
  core::Vec2 centre(double x_m, double y_m, double theta_rad) const;

  /// True if the point lies inside the rectangle (boundary included).
  bool contains(double x_m, double y_m, double theta_rad, const core::Vec2 & point) const;
};

/// A footprint placed in the map frame (rear axle at x, y with heading theta).
struct PlacedFootprint
{
  Footprint body;
  double x_m{0.0};
  double y_m{0.0};
  double theta_rad{0.0};
};

/// True if the two rectangles, each grown by `margin_m` on every side, share a point
/// (separating-axis test on the four edge normals; touching counts as overlap).
bool footprints_overlap(const PlacedFootprint & a, const PlacedFootprint & b, double margin_m = 0.0);

}  // namespace coopnav::kinematics

#endif  // COOPNAV__KINEMATICS__FOOTPRINT_HPP_
