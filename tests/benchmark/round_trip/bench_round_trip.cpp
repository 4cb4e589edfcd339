// bench_round_trip: the order -> ACK round trip of the coordination protocol between two
// processes, through coopnav's middleware interface (so the figure includes the neutral
// type conversion, validity checks and counters, not only the vendor).
//   bench_round_trip --role vehicle [--set dds.vendor=...]            answers every order
//   bench_round_trip --role owner --count 1000 [--set dds.vendor=...] prints median / p99
// Both poll their reader every --poll-us microseconds (the fleet's loops poll at their
// control rate, which is what bounds the round trip inside a running fleet).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <thread>

#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/runtime/process.hpp"

namespace
{
using namespace coopnav;
using Clock = std::chrono::steady_clock;

std::string role;
int count = 1000;
int poll_us = 20;
double pause_ms = 0.0;

void nap() { std::this_thread::sleep_for(std::chrono::microseconds(poll_us)); }

int run_vehicle(mw::Participant & p)
{
  mw::Subscription<wire::CoordinationOrder> orders(p);
  mw::Publisher<wire::CoordinationAck> acks(p);
  std::uint64_t answered = 0;
  while (!runtime::stop_requested()) {
    for (const auto & o : orders.take()) {
      wire::CoordinationAck a;
      a.vehicle_id = 1;
      a.crossroad_id = o.crossroad_id;
      a.owner_id = o.owner_id;
      a.order_seq = o.order_seq;
      a.stamp_s = o.stamp_s;
      a.accepted = true;
      acks.publish(a);
      ++answered;
    }
    nap();
  }
  spdlog::info("answered {} orders", answered);
  return runtime::kExitOk;
}

int run_owner(mw::Participant & p)
{
  mw::Publisher<wire::CoordinationOrder> orders(p);
  mw::Subscription<wire::CoordinationAck> acks(p);
  // Wait for the peer both ways: a probe order until its ACK comes back.
  const auto give_up = Clock::now() + std::chrono::seconds(20);
  std::uint64_t seq = 0;
  bool matched = false;
  while (!matched && Clock::now() < give_up && !runtime::stop_requested()) {
    wire::CoordinationOrder o;
    o.crossroad_id = 1;
    o.order_seq = ++seq;
    o.vehicles = {1};
    orders.publish(o);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    matched = !acks.take().empty();
  }
  if (!matched) {
    std::cerr << "bench_round_trip: no ACK from a vehicle peer within 20 s\n";
    return runtime::kExitFailure;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  acks.take();
  std::vector<double> rtt_us;
  int lost = 0;
  for (int i = 0; i < count && !runtime::stop_requested(); ++i) {
    wire::CoordinationOrder o;
    o.crossroad_id = 1;
    o.order_seq = ++seq;
    o.vehicles = {1};
    const auto t0 = Clock::now();
    orders.publish(o);
    bool got = false;
    while (!got && Clock::now() - t0 < std::chrono::seconds(1)) {
      for (const auto & a : acks.take()) {
        got = got || a.order_seq == o.order_seq;
      }
      if (!got) {
        nap();
      }
    }
    if (got) {
      rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    } else {
      ++lost;
    }
    if (pause_ms > 0) {
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(pause_ms));
    }
  }
  std::sort(rtt_us.begin(), rtt_us.end());
  auto q = [&](double f) { return rtt_us.empty() ? 0.0 : rtt_us[static_cast<std::size_t>(f * (rtt_us.size() - 1))]; };
  std::cout << "vendor=" << mw::to_string(p.vendor()) << " samples=" << rtt_us.size() << " lost=" << lost
            << " median_us=" << q(0.5) << " p99_us=" << q(0.99) << " max_us=" << (rtt_us.empty() ? 0.0 : rtt_us.back())
            << "\n";
  return lost == 0 ? runtime::kExitOk : runtime::kExitFailure;
}

int body(const config::Config & cfg)
{
  const bool owner = role == "owner";
  auto p = mw::make_participant(runtime::participant_config(
    cfg, "bench-" + role, owner ? runtime::Role::Infrastructure : runtime::Role::Vehicle, owner ? 0 : 1));
  return owner ? run_owner(*p) : run_vehicle(*p);
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"bench_round_trip: order -> ACK round trip between two processes (run a vehicle, then an owner)"};
  app.add_option("--role", role, "owner (measures) or vehicle (answers)")->required()->check(CLI::IsMember({"owner", "vehicle"}));
  app.add_option("--count", count, "round trips to measure")->check(CLI::Range(1, 10000000));
  app.add_option("--poll-us", poll_us, "reader polling period [us]")->check(CLI::Range(0, 1000000));
  app.add_option("--pause-ms", pause_ms, "pause between round trips [ms]")->check(CLI::Range(0.0, 10000.0));
  return runtime::run_process("bench_round_trip", app, argc, argv, body);
}
