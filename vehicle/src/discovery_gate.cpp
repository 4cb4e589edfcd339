#include "coopnav/vehicle/discovery_gate.hpp"

namespace coopnav::vehicle
{

DiscoveryGate::DiscoveryGate(const DiscoveryGateParams & params) : params_(params) {}

bool DiscoveryGate::update(double elapsed_s, int matched_writers, int matched_readers)
{
  if (open_) {
    return true;
  }
  if (matched_writers > writers_ || matched_readers > readers_) {
    last_match_s_ = elapsed_s;
  }
  writers_ = matched_writers;
  readers_ = matched_readers;
  const bool quiet = elapsed_s - last_match_s_ >= params_.quiet_s;
  if (elapsed_s >= params_.min_s && (quiet || elapsed_s >= params_.max_s)) {
    open_ = true;
    timed_out_ = !quiet;
  }
  return open_;
}

}  // namespace coopnav::vehicle
