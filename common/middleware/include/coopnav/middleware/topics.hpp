#ifndef COOPNAV__MIDDLEWARE__TOPICS_HPP_
#define COOPNAV__MIDDLEWARE__TOPICS_HPP_

#include <string>
#include <vector>

#include "coopnav/middleware/qos.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::mw
{

/// One DDS topic per wire type: the table in topics.cpp is the one place that names the
/// topics and gives each its QoS.
struct TopicSpec
{
  wire::MsgType type;
  const char* name;       ///< DDS topic name, identical for both vendors
  const char* short_name; ///< used in configuration (faults.topics) and summaries
  Qos qos;
};

const TopicSpec& topic_spec(wire::MsgType type);
const std::vector<TopicSpec>& all_topics();
/// Looks a topic up by short name; nullptr when unknown.
const TopicSpec* find_topic(const std::string& short_name);

template <class T>
const TopicSpec& topic_of()
{
  return topic_spec(wire::MsgTraits<T>::type);
}

}  // namespace coopnav::mw

#endif  // COOPNAV__MIDDLEWARE__TOPICS_HPP_
