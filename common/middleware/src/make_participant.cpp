#include "coopnav/middleware/make_participant.hpp"

#include <chrono>
#include <string>

#include "backends.hpp"

namespace coopnav::mw
{
namespace
{

double steady_now_s()
{
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

/// Counts traffic per topic and guards the wire in both directions: an invalid sample is
/// never sent, and one received (hostile or corrupt) never reaches the application.
class InstrumentedParticipant final : public Participant
{
public:
  InstrumentedParticipant(ParticipantPtr inner, FaultConfig faults)
  : inner_(std::move(inner)), faults_(std::move(faults))
  {
  }

  Vendor vendor() const override { return inner_->vendor(); }

  RawWriterPtr create_writer(const TopicSpec& topic, const EndpointOptions& opts) override
  {
    return std::make_unique<Writer>(inner_->create_writer(topic, opts), topic, stats_[topic.short_name]);
  }

  RawReaderPtr create_reader(const TopicSpec& topic, const EndpointOptions& opts) override
  {
    std::optional<FaultInjector> injector;
    if (faults_.applies_to(topic.short_name)) {
      injector.emplace(faults_, next_stream_++);
    }
    return std::make_unique<Reader>(
      inner_->create_reader(topic, opts), topic, stats_[topic.short_name], std::move(injector));
  }

  TrafficStats stats() const override { return stats_; }

private:
  class Writer final : public RawWriter
  {
  public:
    Writer(RawWriterPtr inner, const TopicSpec& topic, TopicCounters& counters)
    : inner_(std::move(inner)), type_(topic.type), counters_(counters)
    {
    }
    bool write(const void* sample) override
    {
      if (!valid(type_, sample) || !inner_->write(sample)) {
        ++counters_.write_errors;
        return false;
      }
      ++counters_.sent;
      return true;
    }
    int matched_readers() const override { return inner_->matched_readers(); }

  private:
    RawWriterPtr inner_;
    wire::MsgType type_;
    TopicCounters& counters_;
  };

  class Reader final : public RawReader
  {
  public:
    Reader(RawReaderPtr inner, const TopicSpec& topic, TopicCounters& counters,
           std::optional<FaultInjector> injector)
    : inner_(std::move(inner)), type_(topic.type), counters_(counters), injector_(std::move(injector))
    {
    }
    void take(std::vector<std::any>& out) override
    {
      batch_.clear();
      inner_->take(batch_);
      counters_.received += batch_.size();
      if (injector_) {
        injector_->process(batch_, steady_now_s(), counters_);
      }
      for (auto& sample : batch_) {
        if (!valid_any(type_, sample)) {
          ++counters_.invalid;
          continue;
        }
        ++counters_.delivered;
        out.push_back(std::move(sample));
      }
    }
    ReaderStatus status() const override { return inner_->status(); }

  private:
    RawReaderPtr inner_;
    wire::MsgType type_;
    TopicCounters& counters_;
    std::optional<FaultInjector> injector_;
    std::vector<std::any> batch_;
  };

  static bool valid(wire::MsgType type, const void* sample)
  {
    switch (type) {
#define COOPNAV_VALID_CASE(T) \
  case wire::MsgType::T:      \
    return wire::is_valid(*static_cast<const wire::T*>(sample));
      COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_VALID_CASE)
#undef COOPNAV_VALID_CASE
    }
    return false;
  }

  static bool valid_any(wire::MsgType type, const std::any& sample)
  {
    switch (type) {
#define COOPNAV_VALID_ANY_CASE(T)                   \
  case wire::MsgType::T: {                          \
    const auto* p = std::any_cast<wire::T>(&sample); \
    return p != nullptr && wire::is_valid(*p);      \
  }
      COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_VALID_ANY_CASE)
#undef COOPNAV_VALID_ANY_CASE
    }
    return false;
  }

  ParticipantPtr inner_;
  FaultConfig faults_;
  TrafficStats stats_;  // std::map: references stay valid as topics are added
  std::uint64_t next_stream_{0};
};

}  // namespace

ParticipantPtr make_participant(const ParticipantConfig& config)
{
  ParticipantPtr backend = config.vendor == Vendor::FastDds ? make_fastdds_participant(config)
                                                            : make_cyclonedds_participant(config);
  return std::make_unique<InstrumentedParticipant>(std::move(backend), config.faults);
}

}  // namespace coopnav::mw
