#ifndef COOPNAV__TESTS__TIJI__RANDOM_PROBLEMS_HPP_
#define COOPNAV__TESTS__TIJI__RANDOM_PROBLEMS_HPP_

#include <cmath>
#include <random>

#include "coopnav/tiji/tiji.hpp"

namespace coopnav::tiji::testing
{

/// A goal reachable by construction: the end of the bounded rollout of random polynomial
/// coefficients (the same control family Tiji searches), so a solution with J = 0 exists.
/// Problems that turn by more than 2 rad (loops, not local planning) are redrawn.
inline Problem reachable_problem(std::mt19937 & rng, const Solver & solver, TimeMode mode)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto & car = solver.car();
  for (;;) {
    State s0{40.0 * u(rng) - 20.0, 40.0 * u(rng) - 20.0, 6.0 * u(rng) - 3.0,
             (2.0 * u(rng) - 1.0) * 0.3, u(rng) * car.v_max_mps};
    const double T = 1.0 + 3.0 * u(rng);
    Coefficients p;
    p << (2 * u(rng) - 1) * 0.3, (2 * u(rng) - 1) * 0.1 / T, (2 * u(rng) - 1) * 0.05 / (T * T),
      (2 * u(rng) - 1) * 2.0, (2 * u(rng) - 1) * 1.0 / T, (2 * u(rng) - 1) * 0.3 / (T * T);
    const Trajectory tr = solver.rollout(s0, p, T);
    double turn = 0.0;
    for (const auto & smp : tr) {
      turn = std::max(turn, std::abs(smp.state.theta_rad - s0.theta_rad));
    }
    if (turn > 2.0) {
      continue;
    }
    Problem pb{s0, tr.back().state, T, mode};
    if (mode == TimeMode::kFree) {
      pb.t_g_s = T * (0.7 + 0.6 * u(rng));  // the caller's t_g is only an estimate
    }
    return pb;
  }
}

}  // namespace coopnav::tiji::testing

#endif  // COOPNAV__TESTS__TIJI__RANDOM_PROBLEMS_HPP_
