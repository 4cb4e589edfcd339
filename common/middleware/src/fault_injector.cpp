#include "coopnav/middleware/fault.hpp"

#include <algorithm>

namespace coopnav::mw
{

bool FaultConfig::applies_to(const std::string& topic_short_name) const
{
  return active() &&
         (topics.empty() || std::find(topics.begin(), topics.end(), topic_short_name) != topics.end());
}

FaultInjector::FaultInjector(const FaultConfig& config, std::uint64_t stream_id)
: config_(config), rng_(config.seed * 0x9E3779B97F4A7C15ull + stream_id)
{
}

void FaultInjector::process(std::vector<std::any>& batch, double now_s, TopicCounters& counters)
{
  ++call_;
  std::vector<std::any> deliver;
  deliver.reserve(batch.size());
  auto emit = [&](std::any&& sample) {
    // A sample held back for reordering goes out right behind the next one.
    deliver.push_back(std::move(sample));
    if (reorder_hold_) {
      deliver.push_back(std::move(*reorder_hold_));
      reorder_hold_.reset();
    }
  };
  // Reordering applies to late samples too (once due): lateness alone reorders only samples
  // whose delays differ by more than their spacing.
  auto pass_on = [&](std::any&& sample, bool reorder) {
    if (reorder && !reorder_hold_) {
      ++counters.reordered;
      reorder_hold_ = std::move(sample);
      hold_call_ = call_;
    } else {
      emit(std::move(sample));
    }
  };
  for (auto& sample : batch) {
    if (unit_(rng_) < config_.drop) {
      ++counters.dropped;
      continue;
    }
    const int copies = unit_(rng_) < config_.duplicate ? 2 : 1;
    if (copies == 2) {
      ++counters.duplicated;
    }
    for (int c = 0; c < copies; ++c) {
      std::any s = c + 1 < copies ? sample : std::move(sample);
      double delay_ms = 0.0;
      if (config_.delay_max_ms > 0.0) {
        delay_ms = config_.delay_min_ms + unit_(rng_) * (config_.delay_max_ms - config_.delay_min_ms);
      }
      const bool reorder = config_.reorder > 0.0 && unit_(rng_) < config_.reorder;
      if (delay_ms > 0.0) {
        ++counters.delayed;
        delayed_.push(Held{now_s + delay_ms / 1000.0, order_++, std::move(s), reorder});
      } else {
        pass_on(std::move(s), reorder);
      }
    }
  }
  while (!delayed_.empty() && delayed_.top().due_s <= now_s) {
    // priority_queue::top is const; the element is popped right after, so moving is safe.
    auto& top = const_cast<Held&>(delayed_.top());
    std::any s = std::move(top.sample);
    const bool reorder = top.reorder;
    delayed_.pop();
    pass_on(std::move(s), reorder);
  }
  // Nothing overtook the held sample since the last poll: let it go rather than hold it
  // for as long as the stream stays quiet.
  if (reorder_hold_ && hold_call_ < call_) {
    deliver.push_back(std::move(*reorder_hold_));
    reorder_hold_.reset();
  }
  batch = std::move(deliver);
}

}  // namespace coopnav::mw
