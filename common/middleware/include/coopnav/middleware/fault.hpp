#ifndef COOPNAV__MIDDLEWARE__FAULT_HPP_
#define COOPNAV__MIDDLEWARE__FAULT_HPP_

#include <any>
#include <cstdint>
#include <functional>
#include <optional>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "coopnav/middleware/participant.hpp"

namespace coopnav::mw
{

/// Message faults injected on the receiving side of every matching topic, so that each
/// reader loses and delays samples independently, as a lossy radio link would.
struct FaultConfig
{
  double drop{0.0};          ///< probability a received sample is discarded
  double delay_min_ms{0.0};  ///< lateness, uniform in [min, max] wall milliseconds
  double delay_max_ms{0.0};
  double duplicate{0.0};     ///< probability a sample is delivered twice
  double reorder{0.0};       ///< probability a sample is held back behind the next one
  std::uint64_t seed{1};
  std::vector<std::string> topics;  ///< topic short names; empty = every topic

  bool active() const
  {
    return drop > 0.0 || delay_max_ms > 0.0 || duplicate > 0.0 || reorder > 0.0;
  }
  bool applies_to(const std::string& topic_short_name) const;
};

/// The fault decisions for one reader, independent of DDS so that it is unit tested.
/// Not thread-safe.
class FaultInjector
{
public:
  FaultInjector(const FaultConfig& config, std::uint64_t stream_id);

  /// Applies faults to `batch` (the samples just received, in order) at wall time `now_s`,
  /// replacing it with the samples to deliver now, which includes held samples now due.
  void process(std::vector<std::any>& batch, double now_s, TopicCounters& counters);
  std::size_t held() const { return delayed_.size() + (reorder_hold_.has_value() ? 1 : 0); }

private:
  struct Held
  {
    double due_s;
    std::uint64_t order;  // FIFO among equal due times
    std::any sample;
    bool reorder;  // once due, held back behind the next sample
    bool operator>(const Held& o) const { return due_s != o.due_s ? due_s > o.due_s : order > o.order; }
  };

  FaultConfig config_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::priority_queue<Held, std::vector<Held>, std::greater<Held>> delayed_;
  std::uint64_t order_{0};
  std::optional<std::any> reorder_hold_;
  std::uint64_t call_{0};       // process() calls so far
  std::uint64_t hold_call_{0};  // call in which reorder_hold_ was taken
};

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__FAULT_HPP_
