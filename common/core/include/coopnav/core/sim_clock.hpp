#ifndef COOPNAV__CORE__SIM_CLOCK_HPP_
#define COOPNAV__CORE__SIM_CLOCK_HPP_

#include <chrono>
#include <cstdint>

namespace coopnav::core
{

/// The fleet's shared simulation clock: sim_time = (wall - epoch) * time_scale.
///
/// Every process of one run gets the same epoch (Unix time, from the deploy script) and the
/// same scale, so all of them agree on simulated time without exchanging messages. A scale
/// below 1 runs a large fleet slower than real time. Algorithms never read this clock: the
/// processes pass the time in.
class SimClock
{
public:
  /// \param epoch_unix_s wall-clock instant [s since Unix epoch] at which sim time is 0.
  /// \param time_scale simulated seconds per wall second, > 0.
  SimClock(double epoch_unix_s, double time_scale);

  /// Current simulated time [s]; negative before the epoch.
  double now_s() const;
  /// Wall-clock duration [s] that spans `sim_s` simulated seconds.
  double to_wall_s(double sim_s) const { return sim_s / time_scale_; }
  /// Wall instant (system_clock) at which sim time reaches `sim_s`.
  std::chrono::system_clock::time_point wall_at(double sim_s) const;

  double epoch_unix_s() const { return epoch_unix_s_; }
  double time_scale() const { return time_scale_; }

  /// Current wall time [s since Unix epoch].
  static double wall_now_unix_s();

private:
  double epoch_unix_s_;
  double time_scale_;
};

}  // namespace coopnav::core

#endif  // COOPNAV__CORE__SIM_CLOCK_HPP_
