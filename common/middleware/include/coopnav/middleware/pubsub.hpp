#ifndef COOPNAV__MIDDLEWARE__PUBSUB_HPP_
#define COOPNAV__MIDDLEWARE__PUBSUB_HPP_

#include <any>
#include <utility>
#include <vector>

#include "coopnav/middleware/participant.hpp"

namespace coopnav::mw
{

/// Typed writer of the one topic that carries wire type T.
template <class T>
class Publisher
{
public:
  explicit Publisher(Participant& participant, const EndpointOptions& opts = {})
  : writer_(participant.create_writer(topic_of<T>(), opts))
  {
  }
  /// False when the sample is invalid (wire::is_valid) or the vendor refused it.
  bool publish(const T& sample) { return writer_->write(&sample); }
  int matched_readers() const { return writer_->matched_readers(); }

private:
  RawWriterPtr writer_;
};

/// Typed reader of the one topic that carries wire type T. Polled from the process's
/// main loop: take() never blocks and never calls back.
template <class T>
class Subscription
{
public:
  explicit Subscription(Participant& participant, const EndpointOptions& opts = {})
  : reader_(participant.create_reader(topic_of<T>(), opts))
  {
  }
  std::vector<T> take()
  {
    buffer_.clear();
    reader_->take(buffer_);
    std::vector<T> out;
    out.reserve(buffer_.size());
    for (auto& sample : buffer_) {
      out.push_back(std::any_cast<T&&>(std::move(sample)));
    }
    return out;
  }
  ReaderStatus status() const { return reader_->status(); }

private:
  RawReaderPtr reader_;
  std::vector<std::any> buffer_;
};

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__PUBSUB_HPP_
