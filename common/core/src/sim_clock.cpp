#include "coopnav/core/sim_clock.hpp"

#include <stdexcept>

namespace coopnav::core
{

SimClock::SimClock(double epoch_unix_s, double time_scale)
: epoch_unix_s_(epoch_unix_s), time_scale_(time_scale)
{
  if (!(time_scale > 0.0)) {
    throw std::invalid_argument("SimClock: time_scale must be > 0");
  }
}

double SimClock::wall_now_unix_s()
{
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

double SimClock::now_s() const { return (wall_now_unix_s() - epoch_unix_s_) * time_scale_; }

std::chrono::system_clock::time_point SimClock::wall_at(double sim_s) const
{
  using namespace std::chrono;
  const double wall = epoch_unix_s_ + sim_s / time_scale_;
  return system_clock::time_point(duration_cast<system_clock::duration>(duration<double>(wall)));
}

}  // namespace coopnav::core
