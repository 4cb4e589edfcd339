#ifndef COOPNAV__TIJI__PARAMS_HPP_
#define COOPNAV__TIJI__PARAMS_HPP_

namespace coopnav::tiji
{

/// \brief Tuning of Tiji, DL-Tiji and the MDL goal selection (thesis §5.2.2-5.2.3, Alg. 1-4).
///
/// Filled by the process layer from YAML keys `tiji.*` (same names). With the default weights
/// lambda_j = 1 / tol_j^2 and epsilon = 1, "J <= epsilon" implies |dx|, |dy| <= 0.1 m,
/// |dtheta| <= 0.02 rad, |dphi| <= 0.05 rad and |dv| <= 0.1 m/s at the goal.
struct Params
{
  // --- Alg. 1 (Tiji) ---
  double epsilon{1.0};            ///< success threshold on J (eq 5.11, J not squared)
  int i_max{40};                  ///< maximum correction iterations
  double lambda_x{100.0};         ///< weight of dx^2 [1/m^2]
  double lambda_y{100.0};         ///< weight of dy^2 [1/m^2]
  double lambda_theta{2500.0};    ///< weight of dtheta^2 [1/rad^2]
  double lambda_phi{400.0};       ///< weight of dphi^2 [1/rad^2]
  double lambda_v{100.0};         ///< weight of dv^2 [s^2/m^2]
  double tau{1.0};                ///< initial correction coefficient (eq 5.13), halved on backtracking
  int backtracking_max{8};        ///< halvings of tau tried before giving up on an iteration
  double damping{1e-6};           ///< Levenberg-Marquardt term of the damped pseudo-inverse
  double dt_s{0.05};              ///< integration step, the control is held per step [s]
  double t_g_min_s{0.3};          ///< lower bound on t_g when it is optimised [s]
  double t_g_max_s{60.0};         ///< upper bound on t_g when it is optimised [s]

  // --- Alg. 2-4 (DL-Tiji) ---
  int split_max{5};               ///< largest n tried by DL-Tiji (Alg. 4 threshold)
  int split_depth_max{1};         ///< recursion depth of Alg. 3 (a piece that leaves the road is split again)
  /// Clearance kept between the footprint and the lane edge [m]. The footprint is checked at
  /// the samples only; 5 cm covers the motion in between (measured: up to 3 cm at the front
  /// corner on Krems turns at 7 m/s with dt 0.05 s).
  double lane_margin_m{0.05};
  double intermediate_speed_tolerance_mps{1.0};  ///< |dv| tolerated at split states [m/s]
  double intermediate_phi_tolerance_rad{0.2};    ///< |dphi| tolerated at split states [rad]

  // --- MDL goal selection (§5.2.3 "Computation of the input values") ---
  double horizon_m{25.0};         ///< delta: goal distance ahead along the itinerary [m]
  double a_lat_max_mps2{2.5};     ///< v_g is capped by sqrt(a_lat_max / |kappa|) in curves [m/s^2]
  double a_plan_fraction{0.8};    ///< v_g is capped by what a_plan_fraction * a_max reaches over delta
  double curvature_window_m{6.0}; ///< arc length over which the goal's curvature is taken (max) [m]
};

}  // namespace coopnav::tiji

#endif  // COOPNAV__TIJI__PARAMS_HPP_
