#ifndef COOPNAV__KINEMATICS__CAR_PARAMS_HPP_
#define COOPNAV__KINEMATICS__CAR_PARAMS_HPP_

namespace coopnav::kinematics
{

/// \brief Geometry and motion bounds of a car-like vehicle (thesis §5.2.3, eq 5.14-5.15).
///
/// Defaults describe a small urban car (Renault Zoe / Peugeot 208 class) driven at 36 km/h
/// (a city centre with 30-50 km/h zones). The process layer fills this from the YAML keys
/// `vehicle.*` of the same names (runtime::car_params); deploy/config/default.yaml holds the
/// same defaults, checked by a test. Plain data: copy freely.
struct CarParams
{
  double wheelbase_m{2.5};        ///< L: rear axle to front axle [m]
  double v_max_mps{10.0};         ///< forward speed bound, v in [0, v_max] (36 km/h) [m/s]
  double a_max_mps2{2.0};         ///< |a| <= a_max, symmetric (comfortable braking) [m/s^2]
  double phi_max_rad{0.55};       ///< |phi| <= phi_max, ~31.5 deg: min rear-axle radius 4.1 m [rad]
  double zeta_max_radps{0.6};     ///< |zeta| <= zeta_max, steering rate [rad/s]
  double length_m{4.0};           ///< body length, bumper to bumper [m]
  double width_m{1.8};            ///< body width [m]
  double rear_axle_offset_m{0.8}; ///< rear bumper to rear axle (the state's reference point) [m]
};

}  // namespace coopnav::kinematics

#endif  // COOPNAV__KINEMATICS__CAR_PARAMS_HPP_
