// coopnav-wire-peer: one end of the cross-process wire tests. `send` publishes a fully
// populated sample of every IDL type (keys 1..N) until stopped; `receive` checks that each
// type arrives with every field intact (rebuilt from its key) and exits 0 when all did.
// It prints "vendor=<name>" first, so tests see which vendor the configuration selected.
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <set>
#include <thread>

#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/runtime/process.hpp"
#include "coopnav/wire/testing.hpp"

namespace
{

using namespace coopnav;

struct AllPublishers
{
#define COOPNAV_PUB_MEMBER(T) mw::Publisher<wire::T> T;
  COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_PUB_MEMBER)
#undef COOPNAV_PUB_MEMBER
};

int run_send(mw::Participant& participant, int keys, double period_s)
{
#define COOPNAV_PUB_INIT(T) mw::Publisher<wire::T>(participant),
  AllPublishers pubs{COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_PUB_INIT)};
#undef COOPNAV_PUB_INIT
  std::uint64_t rounds = 0;
  while (!runtime::stop_requested()) {
    for (std::uint32_t k = 1; k <= static_cast<std::uint32_t>(keys); ++k) {
#define COOPNAV_PUB_SEND(T)        \
  {                                \
    wire::T m;                     \
    wire::testing::fill(k, m);     \
    pubs.T.publish(m);             \
  }
      COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_PUB_SEND)
#undef COOPNAV_PUB_SEND
    }
    ++rounds;
    runtime::sleep_until(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                               std::chrono::duration<double>(period_s)));
  }
  spdlog::info("sent {} rounds", rounds);
  return runtime::kExitOk;
}

int run_receive(mw::Participant& participant, int keys, double timeout_s)
{
#define COOPNAV_SUB_MEMBER(T) mw::Subscription<wire::T> sub_##T(participant);
  COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_SUB_MEMBER)
#undef COOPNAV_SUB_MEMBER
  std::set<std::string> complete;
  std::map<std::string, std::set<std::uint32_t>> seen;
  int mismatches = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                             std::chrono::duration<double>(timeout_s));
  while (!runtime::stop_requested() && std::chrono::steady_clock::now() < deadline &&
         complete.size() < wire::kMsgTypeCount) {
#define COOPNAV_SUB_CHECK(T)                                                           \
  for (const auto& got : sub_##T.take()) {                                             \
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
  }
    COOPNAV_WIRE_FOR_EACH_TOPIC_TYPE(COOPNAV_SUB_CHECK)
#undef COOPNAV_SUB_CHECK
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::cout << "types complete " << complete.size() << "/" << wire::kMsgTypeCount << ", mismatches "
            << mismatches << std::endl;
  return complete.size() == wire::kMsgTypeCount && mismatches == 0 ? runtime::kExitOk : runtime::kExitFailure;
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
  app.add_option("mode", mode, "send | receive")->required()->check(CLI::IsMember({"send", "receive"}));
  app.add_option("--keys", keys, "distinct keys (instances) per type")->check(CLI::Range(1, 1000));
  app.add_option("--timeout", timeout_s, "receive: give up after this many seconds");
  app.add_option("--period", period_s, "send: seconds between rounds");
  app.add_option("--index", index, "process index (vendor choice under dds.vendor=mixed)");
  return runtime::run_process("wire-peer", app, argc, argv, [&](const config::Config& cfg) {
    const auto pc = runtime::participant_config(cfg, "wire-peer-" + mode, runtime::Role::Tool, index);
    auto participant = mw::make_participant(pc);
    std::cout << "vendor=" << mw::to_string(participant->vendor()) << std::endl;
    return mode == "send" ? run_send(*participant, keys, period_s) : run_receive(*participant, keys, timeout_s);
  });
}
