#ifndef COOPNAV__MIDDLEWARE__PARTITIONED_HPP_
#define COOPNAV__MIDDLEWARE__PARTITIONED_HPP_

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "coopnav/middleware/pubsub.hpp"

namespace coopnav::mw
{

/// \brief Writers of one topic, one per DDS partition, made on first use. A vehicle publishes
/// its state into the partition of the tile it is in, an owner its orders and slot tables into
/// that of their crossroad's tile. prepare() makes a writer before it is needed (the car's next
/// tile; a crossroad that a route just heard comes through), so that the readers there have
/// matched it before it carries samples: endpoint discovery takes milliseconds to seconds, and
/// what a volatile writer sends before the match never reaches the reader.
template <class T>
class PartitionedPublisher
{
public:
  explicit PartitionedPublisher(Participant& participant) : participant_(participant) {}

  void prepare(const std::string& partition) { writer(partition); }
  /// Whether the writer of `partition` is made.
  bool has(const std::string& partition) const { return writers_.count(partition) != 0; }
  bool publish(const T& sample, const std::string& partition)
  {
    return writer(partition).publish(sample);
  }
  /// Deletes the writers of every partition not in `keep` (a tile left behind).
  void retain(const std::set<std::string>& keep)
  {
    for (auto it = writers_.begin(); it != writers_.end();) {
      it = keep.count(it->first) != 0 ? std::next(it) : writers_.erase(it);
    }
  }
  /// Deletes every writer: the next prepare() or publish() makes it anew, with a new GUID that
  /// every reader discovers afresh (the repair of a match that never happened).
  void renew() { writers_.clear(); }
  std::size_t writers() const { return writers_.size(); }
  /// Readers matched by the writer of `partition` (0 if it has none).
  int matched_readers(const std::string& partition) const
  {
    const auto it = writers_.find(partition);
    return it == writers_.end() ? 0 : it->second.matched_readers();
  }

private:
  Publisher<T>& writer(const std::string& partition)
  {
    auto it = writers_.find(partition);
    if (it == writers_.end()) {
      // "" is the default partition, which is an empty partition list on the wire.
      EndpointOptions opts;
      if (!partition.empty()) {
        opts.partitions.push_back(partition);
      }
      it = writers_.try_emplace(partition, participant_, opts).first;
    }
    return it->second;
  }

  Participant& participant_;
  std::map<std::string, Publisher<T>> writers_;
};

/// \brief A reader of one topic whose partition set follows its process (a vehicle's
/// neighbourhood). A new set gets a new reader at once; the old reader is kept and drained for
/// `handover` (wall time), long enough for the new one to match the writers the two sets
/// share, so moving loses nothing the old set covered. Samples may then arrive twice: every
/// receiver keeps the newest per sender by sequence number (states, routes, platoon messages)
/// or per owner by order_seq (orders, slot tables).
template <class T>
class MovingSubscription
{
public:
  static constexpr std::chrono::seconds kHandover{3};

  /// `wakeup` goes to each of its readers (EndpointOptions::wakeup).
  MovingSubscription(Participant& participant, std::vector<std::string> partitions,
                     std::chrono::steady_clock::duration handover = kHandover,
                     std::shared_ptr<Wakeup> wakeup = nullptr)
  : participant_(participant), handover_(handover), wakeup_(std::move(wakeup))
  {
    set_partitions(std::move(partitions));
  }

  /// Re-subscribes if `partitions` differs (as a set) from the current one; true if it did.
  bool set_partitions(std::vector<std::string> partitions)
  {
    std::sort(partitions.begin(), partitions.end());
    partitions.erase(std::unique(partitions.begin(), partitions.end()), partitions.end());
    if (current_ && partitions == partitions_) {
      return false;
    }
    auto next = std::make_unique<Subscription<T>>(participant_, EndpointOptions{partitions, wakeup_});
    if (current_) {
      retiring_.push_back({std::move(current_), std::chrono::steady_clock::now() + handover_});
    }
    current_ = std::move(next);
    partitions_ = std::move(partitions);
    ++changes_;
    return true;
  }

  std::vector<T> take()
  {
    std::vector<T> out;
    const auto now = std::chrono::steady_clock::now();
    for (auto it = retiring_.begin(); it != retiring_.end();) {
      auto old = it->reader->take();
      out.insert(out.end(), std::make_move_iterator(old.begin()), std::make_move_iterator(old.end()));
      it = now >= it->until ? retiring_.erase(it) : std::next(it);
    }
    auto fresh = current_->take();
    out.insert(out.end(), std::make_move_iterator(fresh.begin()), std::make_move_iterator(fresh.end()));
    return out;
  }

  const std::vector<std::string>& partitions() const { return partitions_; }
  /// Writers matched by the reader of the current set.
  int matched_writers() const { return current_->status().matched_writers; }
  /// Readers alive now (1 + those still handing over).
  std::size_t readers() const { return 1 + retiring_.size(); }
  /// Times the set changed (the first subscription included).
  std::size_t changes() const { return changes_; }

private:
  struct Retiring
  {
    std::unique_ptr<Subscription<T>> reader;
    std::chrono::steady_clock::time_point until;
  };
  Participant& participant_;
  std::chrono::steady_clock::duration handover_;
  std::shared_ptr<Wakeup> wakeup_;
  std::vector<std::string> partitions_;
  std::unique_ptr<Subscription<T>> current_;
  std::vector<Retiring> retiring_;
  std::size_t changes_{0};
};

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__PARTITIONED_HPP_
