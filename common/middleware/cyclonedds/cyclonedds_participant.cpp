// Cyclone DDS 0.10 backend (C API: Debian ships no Cyclone C++ binding). One of the two
// files in the project that include a vendor header; it maps the neutral interface onto
// dds_entity_t handles and the neutral wire types onto idlc's C structs.

#include <dds/dds.h>

#include <map>
#include <memory>
#include <string>

#include "../src/backends.hpp"
#include "coopnav_wire_cyclonedds.hpp"

namespace coopnav::mw
{
namespace
{

dds_duration_t to_duration(double seconds)
{
  return seconds <= 0.0 ? DDS_INFINITY : static_cast<dds_duration_t>(seconds * 1e9);
}

/// RAII for a dds_qos_t built from the neutral QoS; every policy set explicitly.
class CycloneQos
{
public:
  explicit CycloneQos(const Qos& q) : qos_(dds_create_qos())
  {
    dds_qset_reliability(qos_,
                         q.reliability == Reliability::Reliable ? DDS_RELIABILITY_RELIABLE
                                                                : DDS_RELIABILITY_BEST_EFFORT,
                         DDS_MSECS(100));
    dds_qset_durability(qos_, q.durability == Durability::TransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                         : DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, q.depth);
    dds_qset_deadline(qos_, to_duration(q.deadline_s));
    // The same kind as the Fast DDS backend (mw::Qos::liveliness_lease_s): a reader that
    // requests more than a writer offers does not match it, across vendors too.
    dds_qset_liveliness(qos_, DDS_LIVELINESS_MANUAL_BY_TOPIC, to_duration(q.liveliness_lease_s));
    // Cyclone defaults to unlimited instances; keep it so (Fast needs an explicit limit).
    dds_qset_resource_limits(qos_, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  ~CycloneQos() { dds_delete_qos(qos_); }
  CycloneQos(const CycloneQos&) = delete;
  CycloneQos& operator=(const CycloneQos&) = delete;
  dds_qos_t* get() const { return qos_; }

private:
  dds_qos_t* qos_;
};

dds_qos_t* partition_qos(const EndpointOptions& opts)
{
  dds_qos_t* q = dds_create_qos();
  if (!opts.partitions.empty()) {
    std::vector<const char*> names;
    for (const auto& p : opts.partitions) {
      names.push_back(p.c_str());
    }
    dds_qset_partition(q, static_cast<uint32_t>(names.size()), names.data());
  }
  return q;
}

std::string error_text(dds_return_t rc) { return dds_strretcode(rc); }

template <class T>
class CycloneWriter final : public RawWriter
{
public:
  CycloneWriter(dds_entity_t publisher, dds_entity_t writer) : publisher_(publisher), writer_(writer) {}
  ~CycloneWriter() override
  {
    dds_delete(writer_);
    dds_delete(publisher_);
  }
  bool write(const void* sample) override
  {
    VendorT v{};
    wire::cyclonedds::to_vendor(*static_cast<const T*>(sample), v);
    const dds_return_t rc = dds_write(writer_, &v);
    dds_sample_free(&v, wire::cyclonedds::VendorType<T>::descriptor(), DDS_FREE_CONTENTS);
    return rc == DDS_RETCODE_OK;
  }
  int matched_readers() const override
  {
    dds_publication_matched_status_t s{};
    dds_get_publication_matched_status(writer_, &s);
    return static_cast<int>(s.current_count);
  }

private:
  using VendorT = typename wire::cyclonedds::VendorType<T>::Type;
  dds_entity_t publisher_;
  dds_entity_t writer_;
};

/// Tells a waiting main loop that a sample arrived (EndpointOptions::wakeup); called on a
/// Cyclone thread with the reader's Wakeup as `arg`, it takes nothing.
void notify_wakeup(dds_entity_t /*reader*/, void* arg) { static_cast<Wakeup*>(arg)->notify(); }

template <class T>
class CycloneReader final : public RawReader
{
public:
  CycloneReader(dds_entity_t subscriber, dds_entity_t reader, std::shared_ptr<Wakeup> wakeup)
  : subscriber_(subscriber), reader_(reader), wakeup_(std::move(wakeup))
  {
  }
  ~CycloneReader() override
  {
    // Before wakeup_ goes: dds_delete waits for a listener call in progress.
    dds_delete(reader_);
    dds_delete(subscriber_);
  }
  void take(std::vector<std::any>& out) override
  {
    constexpr int kBatch = 64;
    void* samples[kBatch];
    dds_sample_info_t infos[kBatch];
    for (;;) {
      for (auto& s : samples) {
        s = nullptr;  // ask Cyclone to loan its buffers
      }
      const dds_return_t n = dds_take(reader_, samples, infos, kBatch, kBatch);
      if (n <= 0) {
        return;
      }
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) {
          continue;  // dispose/unregister; liveliness is read from status()
        }
        T sample;
        wire::cyclonedds::from_vendor(*static_cast<const VendorT*>(samples[i]), sample);
        out.emplace_back(std::move(sample));
      }
      dds_return_loan(reader_, samples, n);
      if (n < kBatch) {
        return;
      }
    }
  }
  ReaderStatus status() const override
  {
    ReaderStatus r;
    dds_subscription_matched_status_t m{};
    dds_get_subscription_matched_status(reader_, &m);
    r.matched_writers = static_cast<int>(m.current_count);
    dds_liveliness_changed_status_t l{};
    dds_get_liveliness_changed_status(reader_, &l);
    r.alive_writers = static_cast<int>(l.alive_count);
    dds_requested_deadline_missed_status_t d{};
    dds_get_requested_deadline_missed_status(reader_, &d);
    r.deadline_missed = d.total_count;
    dds_sample_lost_status_t lost{};
    dds_get_sample_lost_status(reader_, &lost);
    r.samples_lost = lost.total_count;
    return r;
  }

private:
  using VendorT = typename wire::cyclonedds::VendorType<T>::Type;
  dds_entity_t subscriber_;
  dds_entity_t reader_;
  std::shared_ptr<Wakeup> wakeup_;  ///< the listener's argument
};

class CycloneParticipant final : public Participant
{
public:
  explicit CycloneParticipant(const ParticipantConfig& config)
  {
    if (!config.cyclonedds_uri.empty()) {
      // A second participant in one process (tests) finds the domain already configured.
      const std::string uri = config.cyclonedds_uri == kBuiltinProfile ? kBuiltinCycloneddsConfig
                                                                         : config.cyclonedds_uri;
      domain_ = dds_create_domain(static_cast<dds_domainid_t>(config.domain_id), uri.c_str());
      if (domain_ < 0 && domain_ != DDS_RETCODE_PRECONDITION_NOT_MET) {
        throw MiddlewareError("cyclonedds: cannot create domain " + std::to_string(config.domain_id) +
                              " from '" + config.cyclonedds_uri + "': " + error_text(domain_));
      }
    }
    dds_qos_t* pq = dds_create_qos();
    dds_qset_entity_name(pq, config.name.c_str());
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(config.domain_id), pq, nullptr);
    dds_delete_qos(pq);
    if (participant_ < 0) {
      throw MiddlewareError("cyclonedds: cannot create a participant on domain " +
                            std::to_string(config.domain_id) + ": " + error_text(participant_) +
                            " (on a loopback-only host use deploy/dds/cyclonedds.xml, see DDS-NOTES)");
    }
  }

  ~CycloneParticipant() override
  {
    dds_delete(participant_);
    if (domain_ > 0) {
      dds_delete(domain_);
    }
  }

  Vendor vendor() const override { return Vendor::CycloneDds; }

  RawWriterPtr create_writer(const TopicSpec& topic, const EndpointOptions& opts) override
  {
    switch (topic.type) {
#define COOPNAV_CYC_WRITER(T) \
  case wire::MsgType::T:      \
    return make_writer<wire::T>(topic, opts);
      COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_CYC_WRITER)
#undef COOPNAV_CYC_WRITER
    }
    throw MiddlewareError("cyclonedds: unknown topic type");
  }

  RawReaderPtr create_reader(const TopicSpec& topic, const EndpointOptions& opts) override
  {
    switch (topic.type) {
#define COOPNAV_CYC_READER(T) \
  case wire::MsgType::T:      \
    return make_reader<wire::T>(topic, opts);
      COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_CYC_READER)
#undef COOPNAV_CYC_READER
    }
    throw MiddlewareError("cyclonedds: unknown topic type");
  }

private:
  template <class T>
  dds_entity_t topic_for(const TopicSpec& spec)
  {
    auto it = topics_.find(spec.name);
    if (it != topics_.end()) {
      return it->second;
    }
    const dds_entity_t topic =
      dds_create_topic(participant_, wire::cyclonedds::VendorType<T>::descriptor(), spec.name, nullptr, nullptr);
    if (topic < 0) {
      throw MiddlewareError(std::string("cyclonedds: cannot create topic ") + spec.name + ": " + error_text(topic));
    }
    topics_[spec.name] = topic;
    return topic;
  }

  template <class T>
  RawWriterPtr make_writer(const TopicSpec& spec, const EndpointOptions& opts)
  {
    const dds_entity_t topic = topic_for<T>(spec);
    dds_qos_t* pq = partition_qos(opts);
    const dds_entity_t pub = dds_create_publisher(participant_, pq, nullptr);
    dds_delete_qos(pq);
    CycloneQos wq(spec.qos);
    const dds_entity_t writer = pub < 0 ? pub : dds_create_writer(pub, topic, wq.get(), nullptr);
    if (writer < 0) {
      throw MiddlewareError(std::string("cyclonedds: cannot create writer on ") + spec.name + ": " +
                            error_text(writer));
    }
    return std::make_unique<CycloneWriter<T>>(pub, writer);
  }

  template <class T>
  RawReaderPtr make_reader(const TopicSpec& spec, const EndpointOptions& opts)
  {
    const dds_entity_t topic = topic_for<T>(spec);
    dds_qos_t* sq = partition_qos(opts);
    const dds_entity_t sub = dds_create_subscriber(participant_, sq, nullptr);
    dds_delete_qos(sq);
    CycloneQos rq(spec.qos);
    dds_listener_t* listener = nullptr;
    if (opts.wakeup) {
      listener = dds_create_listener(opts.wakeup.get());
      dds_lset_data_available(listener, notify_wakeup);
    }
    const dds_entity_t reader = sub < 0 ? sub : dds_create_reader(sub, topic, rq.get(), listener);
    if (listener != nullptr) {
      dds_delete_listener(listener);  // the reader keeps a copy
    }
    if (reader < 0) {
      throw MiddlewareError(std::string("cyclonedds: cannot create reader on ") + spec.name + ": " +
                            error_text(reader));
    }
    return std::make_unique<CycloneReader<T>>(sub, reader, opts.wakeup);
  }

  dds_entity_t domain_{0};
  dds_entity_t participant_{0};
  std::map<std::string, dds_entity_t> topics_;
};

}  // namespace

ParticipantPtr make_cyclonedds_participant(const ParticipantConfig& config)
{
  return std::make_unique<CycloneParticipant>(config);
}

}  // namespace coopnav::mw
