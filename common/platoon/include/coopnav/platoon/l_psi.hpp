#ifndef COOPNAV__PLATOON__L_PSI_HPP_
#define COOPNAV__PLATOON__L_PSI_HPP_

namespace coopnav::platoon
{

/// Planar pose and velocity of a unicycle-like vehicle (the leader's reference point, or
/// the follower's rear axle). omega = theta_dot.
struct Motion
{
  double x_m{0.0};
  double y_m{0.0};
  double theta_rad{0.0};
  double v_mps{0.0};
  double omega_radps{0.0};
};

/// Separation l12 and bearing psi12 of follower 2 from leader 1 (Desai et al.'s l-psi
/// formation): the follower's control point P2 = rear axle + d * heading lies at
/// P1 + l (cos(theta1 + psi), sin(theta1 + psi)). Directly behind the leader psi = pi.
struct Formation
{
  double l_m{8.0};
  double psi_rad{3.141592653589793};
};

struct Gains
{
  double k_l{1.0};     ///< [1/s] convergence rate of l
  double k_psi{1.0};   ///< [1/s] convergence rate of psi
  double d_m{1.5};     ///< control point ahead of the follower's rear axle, > 0 [m]
};

/// Follower command (speed and turn rate).
struct Command
{
  double v_mps{0.0};
  double omega_radps{0.0};
};

/// The follower's current l and psi relative to the leader (psi wrapped to (-pi, pi]).
Formation measure(const Motion & leader, const Motion & follower, double d_m);

/// Time derivatives of l and psi (eq 5.40-5.41), with gamma = theta1 + psi - theta2:
///   l_dot   = v2 cos(gamma) - v1 cos(psi) + d omega2 sin(gamma)
///   psi_dot = (v1 sin(psi) - v2 sin(gamma) + d omega2 cos(gamma) - l omega1) / l
Formation rates(const Motion & leader, const Motion & follower, double d_m);

/// The input-output linearising control that makes l_dot = k_l (l_d - l) and
/// psi_dot = k_psi (psi_d - psi) exactly (given the leader's v and omega): solving the two
/// equations above for v2 and omega2. Unbounded: the caller applies the car's bounds
/// (a bounded follower tracks with a lag; see the platoon tests). \pre l > 0, d > 0.
Command l_psi_control(const Motion & leader, const Motion & follower, const Formation & desired,
                      const Gains & gains);

}  // namespace coopnav::platoon

#endif  // COOPNAV__PLATOON__L_PSI_HPP_
