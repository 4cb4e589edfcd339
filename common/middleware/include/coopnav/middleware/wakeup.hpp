#ifndef COOPNAV__MIDDLEWARE__WAKEUP_HPP_
#define COOPNAV__MIDDLEWARE__WAKEUP_HPP_

#include <chrono>
#include <condition_variable>
#include <mutex>

namespace coopnav::mw
{

/// \brief Wakes a process's main loop between its ticks when a sample arrives on a reader
/// made with it (EndpointOptions::wakeup). The loop still takes the samples itself, on its own
/// thread; the vendor's receive thread only calls notify(). Readers whose samples wait for an
/// answer use one (a car's coordination orders, an owner's ACKs): polled at the 20 Hz tick,
/// each side added up to a period to the coordination round trip, whose median was the 50 ms
/// of the tick (docs/PERFORMANCE.md).
///
/// Thread-safe. A sample that arrives while nobody waits is not lost: the next wait returns at
/// once.
class Wakeup
{
public:
  void notify()
  {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      pending_ = true;
    }
    cv_.notify_one();
  }

  /// True as soon as notify() was called since the last wait that returned true; false at
  /// `deadline` if it was not.
  bool wait_until(std::chrono::steady_clock::time_point deadline)
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_until(lock, deadline, [this] { return pending_; })) {
      return false;
    }
    pending_ = false;
    return true;
  }

private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_{false};
};

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__WAKEUP_HPP_
