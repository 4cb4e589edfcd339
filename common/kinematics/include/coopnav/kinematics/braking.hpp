#ifndef COOPNAV__KINEMATICS__BRAKING_HPP_
#define COOPNAV__KINEMATICS__BRAKING_HPP_

namespace coopnav::kinematics
{

/// Distance to stand still from `v_mps` under a constant deceleration `decel_mps2` (> 0) [m].
constexpr double braking_distance(double v_mps, double decel_mps2)
{
  return v_mps * v_mps / (2.0 * decel_mps2);
}

}  // namespace coopnav::kinematics

#endif  // COOPNAV__KINEMATICS__BRAKING_HPP_
