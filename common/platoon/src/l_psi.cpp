#include "coopnav/platoon/l_psi.hpp"

#include <cmath>

#include "coopnav/core/angles.hpp"

namespace coopnav::platoon
{
namespace
{

struct Geometry
{
  double l;
  double psi;
  double gamma;
};

Geometry geometry(const Motion & leader, const Motion & follower, double d_m)
{
  const double px = follower.x_m + d_m * std::cos(follower.theta_rad);
  const double py = follower.y_m + d_m * std::sin(follower.theta_rad);
  const double dx = px - leader.x_m;
  const double dy = py - leader.y_m;
  const double l = std::hypot(dx, dy);
  const double psi = core::wrap_angle(std::atan2(dy, dx) - leader.theta_rad);
  return {l, psi, leader.theta_rad + psi - follower.theta_rad};
}

}  // namespace

Formation measure(const Motion & leader, const Motion & follower, double d_m)
{
  const Geometry g = geometry(leader, follower, d_m);
  return {g.l, g.psi};
}

Formation rates(const Motion & leader, const Motion & follower, double d_m)
{
  const Geometry g = geometry(leader, follower, d_m);
  const double v1 = leader.v_mps;
  const double w1 = leader.omega_radps;
  const double v2 = follower.v_mps;
  const double w2 = follower.omega_radps;
  const double l_dot = v2 * std::cos(g.gamma) - v1 * std::cos(g.psi) + d_m * w2 * std::sin(g.gamma);
  const double psi_dot =
    (v1 * std::sin(g.psi) - v2 * std::sin(g.gamma) + d_m * w2 * std::cos(g.gamma) - g.l * w1) / g.l;
  return {l_dot, psi_dot};
}

Command l_psi_control(const Motion & leader, const Motion & follower, const Formation & desired,
                      const Gains & gains)
{
  const Geometry g = geometry(leader, follower, gains.d_m);
  const double rho_l = gains.k_l * (desired.l_m - g.l);
  const double rho_psi = gains.k_psi * core::wrap_angle(desired.psi_rad - g.psi);
  // v2 cos(gamma) + d w2 sin(gamma) = A and -v2 sin(gamma) + d w2 cos(gamma) = B: a rotation.
  const double a = rho_l + leader.v_mps * std::cos(g.psi);
  const double b = g.l * rho_psi - leader.v_mps * std::sin(g.psi) + g.l * leader.omega_radps;
  const double c = std::cos(g.gamma);
  const double s = std::sin(g.gamma);
  return {a * c - b * s, (a * s + b * c) / gains.d_m};
}

}  // namespace coopnav::platoon
