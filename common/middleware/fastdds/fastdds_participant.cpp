// Fast DDS 2.9 backend (C++ API). One of the two files in the project that include a
// vendor header; it maps the neutral interface onto DomainParticipant/DataWriter/DataReader
// and the neutral wire types onto fastddsgen's classes (generated converters).

#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include "../src/backends.hpp"
#include "coopnav_wire_fastdds.hpp"

namespace coopnav::mw
{
namespace
{

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::types::ReturnCode_t;

constexpr const char* kParticipantProfile = "coopnav_participant";

Duration_t to_duration(double seconds)
{
  if (seconds <= 0.0) {
    return eprosima::fastrtps::c_TimeInfinite;
  }
  const auto sec = static_cast<std::int32_t>(std::floor(seconds));
  return Duration_t(sec, static_cast<std::uint32_t>((seconds - sec) * 1e9));
}

template <class EndpointQos>
void apply_common(const Qos& q, EndpointQos& out)
{
  out.reliability().kind = q.reliability == Reliability::Reliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                   : dds::BEST_EFFORT_RELIABILITY_QOS;
  out.durability().kind = q.durability == Durability::TransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                     : dds::VOLATILE_DURABILITY_QOS;
  out.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  out.history().depth = q.depth;
  out.deadline().period = to_duration(q.deadline_s);
  // MANUAL_BY_TOPIC: every sample asserts its writer (mw::Qos::liveliness_lease_s says why
  // not AUTOMATIC); the announcement period is then unused.
  out.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  out.liveliness().lease_duration = to_duration(q.liveliness_lease_s);
  // Fast's default max_instances is 10 and silently drops instance 11 and up (DDS-NOTES).
  out.resource_limits().max_instances = q.max_instances;
  out.resource_limits().max_samples_per_instance = q.depth;
  out.resource_limits().max_samples = q.max_instances * q.depth;
  out.resource_limits().allocated_samples = 16;
  // Samples with unbounded sequences may outgrow the pre-computed payload size.
  out.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Data sharing is Fast-only shared memory; keep one data path for mixed fleets.
  out.data_sharing().off();
}

template <class T>
class FastWriter final : public RawWriter
{
public:
  FastWriter(dds::DomainParticipant* participant, dds::Publisher* pub, dds::DataWriter* writer)
  : participant_(participant), pub_(pub), writer_(writer)
  {
  }
  ~FastWriter() override
  {
    pub_->delete_datawriter(writer_);
    participant_->delete_publisher(pub_);
  }
  bool write(const void* sample) override
  {
    wire::fastdds::to_vendor(*static_cast<const T*>(sample), vendor_sample_);
    return writer_->write(&vendor_sample_);
  }
  int matched_readers() const override
  {
    dds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }

private:
  using VendorT = typename wire::fastdds::VendorType<T>::Type;
  dds::DomainParticipant* participant_;
  dds::Publisher* pub_;
  dds::DataWriter* writer_;
  VendorT vendor_sample_;
};

/// Tells a waiting main loop that a sample arrived (EndpointOptions::wakeup); called on Fast
/// DDS's receive thread, it takes nothing.
class WakingListener final : public dds::DataReaderListener
{
public:
  explicit WakingListener(std::shared_ptr<Wakeup> wakeup) : wakeup_(std::move(wakeup)) {}
  void on_data_available(dds::DataReader* /*reader*/) override { wakeup_->notify(); }

private:
  std::shared_ptr<Wakeup> wakeup_;
};

template <class T>
class FastReader final : public RawReader
{
public:
  FastReader(dds::DomainParticipant* participant, dds::Subscriber* sub, dds::DataReader* reader,
             std::unique_ptr<WakingListener> listener)
  : participant_(participant), sub_(sub), reader_(reader), listener_(std::move(listener))
  {
  }
  ~FastReader() override
  {
    // Before the listener goes: no callback runs once the reader is deleted.
    sub_->delete_datareader(reader_);
    participant_->delete_subscriber(sub_);
  }
  void take(std::vector<std::any>& out) override
  {
    dds::SampleInfo info;
    while (reader_->take_next_sample(&vendor_sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) {
        continue;  // dispose/unregister notifications; liveliness is read from status()
      }
      T sample;
      wire::fastdds::from_vendor(vendor_sample_, sample);
      out.emplace_back(std::move(sample));
    }
  }
  ReaderStatus status() const override
  {
    ReaderStatus r;
    dds::SubscriptionMatchedStatus m;
    reader_->get_subscription_matched_status(m);
    r.matched_writers = m.current_count;
    dds::LivelinessChangedStatus l;
    reader_->get_liveliness_changed_status(l);
    r.alive_writers = l.alive_count;
    dds::RequestedDeadlineMissedStatus d;
    reader_->get_requested_deadline_missed_status(d);
    r.deadline_missed = static_cast<std::uint64_t>(d.total_count);
    dds::SampleLostStatus lost;
    reader_->get_sample_lost_status(lost);
    r.samples_lost = static_cast<std::uint64_t>(lost.total_count);
    return r;
  }

private:
  using VendorT = typename wire::fastdds::VendorType<T>::Type;
  dds::DomainParticipant* participant_;
  dds::Subscriber* sub_;
  dds::DataReader* reader_;
  std::unique_ptr<WakingListener> listener_;
  VendorT vendor_sample_;
};

class FastParticipant final : public Participant
{
public:
  explicit FastParticipant(const ParticipantConfig& config)
  {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    if (!config.fastdds_profiles_file.empty()) {
      load_profiles_once(config.fastdds_profiles_file);
      participant_ = factory->create_participant_with_profile(config.domain_id, kParticipantProfile);
    } else {
      dds::DomainParticipantQos pq = dds::PARTICIPANT_QOS_DEFAULT;
      pq.name(config.name);
      participant_ = factory->create_participant(config.domain_id, pq);
    }
    if (participant_ == nullptr) {
      throw MiddlewareError("fastdds: cannot create a participant on domain " +
                            std::to_string(config.domain_id));
    }
  }

  ~FastParticipant() override
  {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  Vendor vendor() const override { return Vendor::FastDds; }

  RawWriterPtr create_writer(const TopicSpec& topic, const EndpointOptions& opts) override
  {
    switch (topic.type) {
#define COOPNAV_FAST_WRITER(T) \
  case wire::MsgType::T:       \
    return make_writer<wire::T>(topic, opts);
      COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_FAST_WRITER)
#undef COOPNAV_FAST_WRITER
    }
    throw MiddlewareError("fastdds: unknown topic type");
  }

  RawReaderPtr create_reader(const TopicSpec& topic, const EndpointOptions& opts) override
  {
    switch (topic.type) {
#define COOPNAV_FAST_READER(T) \
  case wire::MsgType::T:       \
    return make_reader<wire::T>(topic, opts);
      COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_FAST_READER)
#undef COOPNAV_FAST_READER
    }
    throw MiddlewareError("fastdds: unknown topic type");
  }

private:
  static void load_profiles_once(const std::string& file)
  {
    static std::mutex mutex;
    static std::map<std::string, bool> loaded;
    std::lock_guard<std::mutex> lock(mutex);
    if (loaded.count(file) != 0U) {
      return;
    }
    auto* factory = dds::DomainParticipantFactory::get_instance();
    if (file == kBuiltinProfile) {
      const std::string xml = kBuiltinFastddsProfiles;
      if (factory->load_XML_profiles_string(xml.c_str(), xml.size()) != ReturnCode_t::RETCODE_OK) {
        throw MiddlewareError("fastdds: built-in XML profiles do not load (deploy/dds/fastdds.xml at build time)");
      }
    } else if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
      throw MiddlewareError("fastdds: cannot load XML profiles file '" + file +
                            "' (missing, unreadable or invalid; Fast DDS logs the parse error)");
    }
    loaded[file] = true;
  }

  template <class T>
  dds::Topic* topic_for(const TopicSpec& spec)
  {
    auto it = topics_.find(spec.name);
    if (it != topics_.end()) {
      return it->second;
    }
    dds::TypeSupport type(new typename wire::fastdds::VendorType<T>::PubSubType());
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw MiddlewareError(std::string("fastdds: cannot register type ") + wire::MsgTraits<T>::type_name);
    }
    dds::Topic* topic = participant_->create_topic(spec.name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) {
      throw MiddlewareError(std::string("fastdds: cannot create topic ") + spec.name);
    }
    topics_[spec.name] = topic;
    return topic;
  }

  template <class T>
  RawWriterPtr make_writer(const TopicSpec& spec, const EndpointOptions& opts)
  {
    dds::Topic* topic = topic_for<T>(spec);
    dds::PublisherQos pq = dds::PUBLISHER_QOS_DEFAULT;
    for (const auto& p : opts.partitions) {
      pq.partition().push_back(p.c_str());
    }
    dds::Publisher* pub = participant_->create_publisher(pq);
    dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
    apply_common(spec.qos, wq);
    wq.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
    dds::DataWriter* writer = pub != nullptr ? pub->create_datawriter(topic, wq) : nullptr;
    if (writer == nullptr) {
      throw MiddlewareError(std::string("fastdds: cannot create writer on ") + spec.name);
    }
    return std::make_unique<FastWriter<T>>(participant_, pub, writer);
  }

  template <class T>
  RawReaderPtr make_reader(const TopicSpec& spec, const EndpointOptions& opts)
  {
    dds::Topic* topic = topic_for<T>(spec);
    dds::SubscriberQos sq = dds::SUBSCRIBER_QOS_DEFAULT;
    for (const auto& p : opts.partitions) {
      sq.partition().push_back(p.c_str());
    }
    dds::Subscriber* sub = participant_->create_subscriber(sq);
    dds::DataReaderQos rq = dds::DATAREADER_QOS_DEFAULT;
    apply_common(spec.qos, rq);
    auto listener = opts.wakeup ? std::make_unique<WakingListener>(opts.wakeup) : nullptr;
    dds::DataReader* reader =
      sub == nullptr ? nullptr
      : listener     ? sub->create_datareader(topic, rq, listener.get(), dds::StatusMask::data_available())
                     : sub->create_datareader(topic, rq);
    if (reader == nullptr) {
      throw MiddlewareError(std::string("fastdds: cannot create reader on ") + spec.name);
    }
    return std::make_unique<FastReader<T>>(participant_, sub, reader, std::move(listener));
  }

  dds::DomainParticipant* participant_{nullptr};
  std::map<std::string, dds::Topic*> topics_;
};

}  // namespace

ParticipantPtr make_fastdds_participant(const ParticipantConfig& config)
{
  return std::make_unique<FastParticipant>(config);
}

}  // namespace coopnav::mw
