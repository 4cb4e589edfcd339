#ifndef COOPNAV__MIDDLEWARE__PARTICIPANT_HPP_
#define COOPNAV__MIDDLEWARE__PARTICIPANT_HPP_

#include <any>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "coopnav/middleware/topics.hpp"
#include "coopnav/middleware/vendor.hpp"
#include "coopnav/middleware/wakeup.hpp"

namespace coopnav::mw
{

/// Per-endpoint options beyond the topic's QoS.
struct EndpointOptions
{
  EndpointOptions() = default;
  EndpointOptions(std::vector<std::string> partitions_in, std::shared_ptr<Wakeup> wakeup_in = nullptr)
  : partitions(std::move(partitions_in)), wakeup(std::move(wakeup_in))
  {
  }

  /// DDS partitions of this endpoint (empty = the default partition). Vehicles use them to
  /// hear only their neighbourhood (see docs/ARCHITECTURE.md "Who hears whom").
  std::vector<std::string> partitions;
  /// Readers only: notified from the vendor's thread whenever a sample arrives (null = none).
  std::shared_ptr<Wakeup> wakeup;
};

/// Reader-side status, cumulative since creation.
struct ReaderStatus
{
  int matched_writers{0};
  int alive_writers{0};             ///< writers whose liveliness is asserted
  std::uint64_t deadline_missed{0}; ///< instances that missed the topic deadline
  std::uint64_t samples_lost{0};    ///< reported lost by the vendor
};

/// Type-erased writer; samples are `const wire::T*` of the topic's type.
class RawWriter
{
public:
  virtual ~RawWriter() = default;
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;
  /// Sends one sample; false when the vendor refused it.
  virtual bool write(const void* sample) = 0;
  virtual int matched_readers() const = 0;

protected:
  RawWriter() = default;
};
using RawWriterPtr = std::unique_ptr<RawWriter>;

/// Type-erased reader; take() appends each sample as a std::any holding a wire::T.
class RawReader
{
public:
  virtual ~RawReader() = default;
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;
  /// Non-blocking: moves every sample received so far into `out`.
  virtual void take(std::vector<std::any>& out) = 0;
  virtual ReaderStatus status() const = 0;

protected:
  RawReader() = default;
};
using RawReaderPtr = std::unique_ptr<RawReader>;

/// Traffic counters of one topic in one process.
struct TopicCounters
{
  std::uint64_t sent{0};
  std::uint64_t write_errors{0};
  std::uint64_t received{0};    ///< samples the vendor handed over
  std::uint64_t delivered{0};   ///< samples given to the application
  std::uint64_t dropped{0};     ///< removed by fault injection
  std::uint64_t delayed{0};     ///< held back by fault injection
  std::uint64_t duplicated{0};
  std::uint64_t reordered{0};
  std::uint64_t invalid{0};     ///< rejected by wire::is_valid (malformed or hostile)
};
using TrafficStats = std::map<std::string, TopicCounters>;  ///< by topic short name

/// Adds `more` into `into`, topic by topic (a process that made its participant anew).
inline void add(TrafficStats& into, const TrafficStats& more)
{
  for (const auto& [topic, c] : more) {
    auto& t = into[topic];
    t.sent += c.sent;
    t.write_errors += c.write_errors;
    t.received += c.received;
    t.delivered += c.delivered;
    t.dropped += c.dropped;
    t.delayed += c.delayed;
    t.duplicated += c.duplicated;
    t.reordered += c.reordered;
    t.invalid += c.invalid;
  }
}

/// One DDS domain participant of one vendor.
///
/// Thread-safety: not thread-safe; a process uses its participant from one thread (the
/// main loop polls readers, and a reader's wakeup only tells it when to). Endpoints must not
/// outlive their participant.
class Participant
{
public:
  virtual ~Participant() = default;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  virtual Vendor vendor() const = 0;
  virtual RawWriterPtr create_writer(const TopicSpec& topic, const EndpointOptions& opts) = 0;
  virtual RawReaderPtr create_reader(const TopicSpec& topic, const EndpointOptions& opts) = 0;
  /// Counters per topic; backends count nothing, the decorator of make_participant does.
  virtual TrafficStats stats() const { return {}; }

protected:
  Participant() = default;
};
using ParticipantPtr = std::unique_ptr<Participant>;

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__PARTICIPANT_HPP_
