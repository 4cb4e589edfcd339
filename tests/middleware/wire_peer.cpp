// coopnav-wire-peer: one end of the cross-process wire tests. `send` publishes a fully
// populated sample of every IDL type (keys 1..N) until stopped; `receive` checks that each
// type arrives with every field intact (rebuilt from its key) and exits 0 when all did.
// It prints "vendor=<name>" first, so tests see which vendor the configuration selected.
// --topics limits either end to some topics (short names, as faults.topics); an endpoint the
// middleware refuses (DDS Security access control) is reported as "writer refused <topic>: ..."
// or "reader refused <topic>: ..." and the others go on.
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "coopnav/middleware/make_participant.hpp"
#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/middleware/topics.hpp"
#include "coopnav/runtime/process.hpp"
#include "coopnav/wire/testing.hpp"

namespace
{

using namespace coopnav;

/// Creates the endpoint of topic T if it is wanted; a refusal is reported, not fatal.
template <class Endpoint, class T>
void open_endpoint(std::optional<Endpoint>& endpoint, mw::Participant& participant,
                   const std::set<std::string>& wanted, const char* what, int& opened)
{
  const char* topic = mw::topic_of<T>().short_name;
  if (!wanted.empty() && wanted.count(topic) == 0) {
    return;
  }
  try {
    endpoint.emplace(participant);
    ++opened;
    std::cout << what << " created " << topic << std::endl;
  } catch (const mw::MiddlewareError& e) {
    std::cout << what << " refused " << topic << ": " << e.what() << std::endl;
  }
}

int run_send(mw::Participant& participant, const std::set<std::string>& wanted, int keys, double period_s)
{
  int opened = 0;
#define COOPNAV_PUB_MEMBER(T)                    \
  std::optional<mw::Publisher<wire::T>> pub_##T; \
  open_endpoint<mw::Publisher<wire::T>, wire::T>(pub_##T, participant, wanted, "writer", opened);
  COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_PUB_MEMBER)
#undef COOPNAV_PUB_MEMBER
  if (opened == 0) {
    std::cout << "no writer created" << std::endl;
    return runtime::kExitFailure;
  }
  std::uint64_t rounds = 0;
  std::uint64_t refused_writes = 0;
  while (!runtime::stop_requested()) {
    for (std::uint32_t k = 1; k <= static_cast<std::uint32_t>(keys); ++k) {
#define COOPNAV_PUB_SEND(T)                    \
  if (pub_##T) {                               \
    wire::T m;                                 \
    wire::testing::fill(k, m);                 \
    if (!pub_##T->publish(m)) ++refused_writes; \
  }
      COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_PUB_SEND)
#undef COOPNAV_PUB_SEND
    }
    ++rounds;
    runtime::sleep_until(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                               std::chrono::duration<double>(period_s)));
  }
  spdlog::info("sent {} rounds ({} writes refused)", rounds, refused_writes);
  return runtime::kExitOk;
}

int run_receive(mw::Participant& participant, const std::set<std::string>& wanted, int keys, double timeout_s)
{
  int opened = 0;
#define COOPNAV_SUB_MEMBER(T)                         \
  std::optional<mw::Subscription<wire::T>> sub_##T; \
  open_endpoint<mw::Subscription<wire::T>, wire::T>(sub_##T, participant, wanted, "reader", opened);
  COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_SUB_MEMBER)
#undef COOPNAV_SUB_MEMBER
  const std::size_t target = wanted.empty() ? wire::kMsgTypeCount : wanted.size();
  std::set<std::string> complete;
  std::map<std::string, std::set<std::uint32_t>> seen;
  int mismatches = 0;
  std::uint64_t samples = 0;
  std::map<std::string, std::uint64_t> per_topic;  // samples heard per topic, valid or not
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                             std::chrono::duration<double>(timeout_s));
  while (!runtime::stop_requested() && std::chrono::steady_clock::now() < deadline && complete.size() < target) {
#define COOPNAV_SUB_CHECK(T)                                                             \
  if (sub_##T) {                                                                         \
    for (const auto& got : sub_##T->take()) {                                            \
      ++samples;                                                                         \
      ++per_topic[mw::topic_of<wire::T>().short_name];                                   \
      wire::T expected;                                                                  \
      wire::testing::fill(wire::MsgTraits<wire::T>::key(got), expected);                 \
      if (got != expected) {                                                             \
        ++mismatches;                                                                    \
        std::cout << "MISMATCH " #T " key " << wire::MsgTraits<wire::T>::key(got) << "\n"; \
        continue;                                                                        \
      }                                                                                  \
      auto& keys_seen = seen[#T];                                                        \
      keys_seen.insert(wire::MsgTraits<wire::T>::key(got));                              \
      if (static_cast<int>(keys_seen.size()) >= keys && complete.insert(#T).second) {    \
        std::cout << "received " #T " ok" << std::endl;                                  \
      }                                                                                  \
    }                                                                                    \
  }
    COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_SUB_CHECK)
#undef COOPNAV_SUB_CHECK
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
#define COOPNAV_SUB_COUNT(T)                                                                  \
  if (sub_##T) {                                                                              \
    std::cout << "samples " << mw::topic_of<wire::T>().short_name << " "                      \
              << per_topic[mw::topic_of<wire::T>().short_name] << std::endl;                  \
  }
  COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_SUB_COUNT)
#undef COOPNAV_SUB_COUNT
  std::cout << "types complete " << complete.size() << "/" << target << ", samples " << samples << ", mismatches "
            << mismatches << std::endl;
  return complete.size() == target && mismatches == 0 ? runtime::kExitOk : runtime::kExitFailure;
}

}  // namespace

int main(int argc, char** argv)
{
  CLI::App app{"coopnav-wire-peer: publish or check one fully populated sample of every IDL type"};
  std::string mode;
  int keys = 3;
  double timeout_s = 30.0;
  double period_s = 0.1;
  int index = 0;
  std::vector<std::string> topics;
  app.add_option("mode", mode, "send | receive")->required()->check(CLI::IsMember({"send", "receive"}));
  app.add_option("--keys", keys, "distinct keys (instances) per type")->check(CLI::Range(1, 1000));
  app.add_option("--timeout", timeout_s, "receive: give up after this many seconds");
  app.add_option("--period", period_s, "send: seconds between rounds");
  app.add_option("--index", index, "process index (vendor choice under dds.vendor=mixed)");
  app.add_option("--topics", topics, "only these topics (short names: vehicle_state, route, order, ...)")
    ->delimiter(',');
  return runtime::run_process("wire-peer", app, argc, argv, [&](const config::Config& cfg) {
    const auto pc = runtime::participant_config(cfg, "wire-peer-" + mode, runtime::Role::Tool, index);
    auto participant = mw::make_participant(pc);
    std::cout << "vendor=" << mw::to_string(participant->vendor()) << std::endl;
    std::set<std::string> wanted;
    for (const auto& t : topics) {
      if (mw::find_topic(t) == nullptr) {
        throw config::ConfigError("--topics: unknown topic '" + t + "'");
      }
      wanted.insert(t);
    }
    return mode == "send" ? run_send(*participant, wanted, keys, period_s)
                          : run_receive(*participant, wanted, keys, timeout_s);
  });
}
