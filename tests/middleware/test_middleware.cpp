// The middleware contract, run for every (writer vendor, reader vendor) pair inside one
// process: delivery, keyed instances beyond Fast's default limit of 10, partitions (fixed and
// moving with a vehicle),
// invalid samples refused, and fault injection measured over real DDS traffic.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include <unistd.h>

#include "child_process.hpp"
#include "coopnav/middleware/make_participant.hpp"
#include "coopnav/middleware/partitioned.hpp"
#include "coopnav/middleware/pubsub.hpp"
#include "coopnav/wire/testing.hpp"

namespace
{

using namespace coopnav;
using namespace std::chrono_literals;

struct VendorPair
{
  mw::Vendor writer;
  mw::Vendor reader;
};

// How gtest (and so the CTest listing) prints a pair, instead of its raw bytes.
void PrintTo(const VendorPair& p, std::ostream* os)
{
  *os << mw::to_string(p.writer) << " -> " << mw::to_string(p.reader);
}

std::string pair_name(const ::testing::TestParamInfo<VendorPair>& info)
{
  return std::string(mw::to_string(info.param.writer)) + "_to_" + mw::to_string(info.param.reader);
}

double wall_now_s()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class MiddlewarePair : public ::testing::TestWithParam<VendorPair>
{
protected:
  mw::ParticipantPtr make(mw::Vendor v, const std::string& name, mw::FaultConfig faults = {})
  {
    mw::ParticipantConfig pc;
    pc.vendor = v;
    pc.domain_id = coopnav::testing::unique_domain_id();
    pc.name = name;
    pc.faults = faults;
    return mw::make_participant(pc);
  }

  /// Waits until both ends see each other: a writer can match a reader before the reader
  /// knows the writer, and a Cyclone reader drops data from a writer it has not discovered.
  template <class Pub, class Sub>
  static bool wait_matched(const Pub& pub, const Sub& sub, int n = 1, std::chrono::milliseconds timeout = 10s)
  {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (pub.matched_readers() < n || sub.status().matched_writers < 1) {
      if (std::chrono::steady_clock::now() > deadline) {
        return false;
      }
      std::this_thread::sleep_for(10ms);
    }
    return true;
  }

  /// Takes from `sub` until `n` samples arrived or `timeout` passed.
  template <class T>
  static std::vector<T> collect(mw::Subscription<T>& sub, std::size_t n, std::chrono::milliseconds timeout = 10s)
  {
    std::vector<T> got;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (got.size() < n && std::chrono::steady_clock::now() < deadline) {
      for (auto& s : sub.take()) {
        got.push_back(std::move(s));
      }
      std::this_thread::sleep_for(2ms);
    }
    return got;
  }
};

TEST_P(MiddlewarePair, ReportsTheVendorItWasBuiltWith)
{
  auto w = make(GetParam().writer, "w");
  EXPECT_EQ(w->vendor(), GetParam().writer);
}

TEST_P(MiddlewarePair, DeliversEveryFieldAndMoreThanTenInstances)
{
  auto w = make(GetParam().writer, "writer");
  auto r = make(GetParam().reader, "reader");
  mw::Subscription<wire::RouteAnnouncement> sub(*r);
  mw::Publisher<wire::RouteAnnouncement> pub(*w);
  ASSERT_TRUE(wait_matched(pub, sub));
  // 50 keyed instances: Fast's default max_instances (10) would silently keep 10 (DDS-NOTES).
  for (std::uint32_t k = 1; k <= 50; ++k) {
    wire::RouteAnnouncement m;
    wire::testing::fill(k, m);
    ASSERT_TRUE(pub.publish(m));
  }
  auto got = collect(sub, 50);
  ASSERT_EQ(got.size(), 50u);
  for (const auto& m : got) {
    wire::RouteAnnouncement expected;
    wire::testing::fill(m.vehicle_id, expected);
    EXPECT_EQ(m, expected);
  }
}

TEST_P(MiddlewarePair, PartitionsSeparateNeighbourhoods)
{
  auto w = make(GetParam().writer, "writer");
  auto r = make(GetParam().reader, "reader");
  mw::Subscription<wire::CoordinationAck> near(*r, mw::EndpointOptions{{"zone_1"}});
  mw::Subscription<wire::CoordinationAck> far(*r, mw::EndpointOptions{{"zone_2"}});
  mw::Publisher<wire::CoordinationAck> pub(*w, mw::EndpointOptions{{"zone_1"}});
  ASSERT_TRUE(wait_matched(pub, near));
  wire::CoordinationAck m;
  wire::testing::fill(4, m);
  ASSERT_TRUE(pub.publish(m));
  EXPECT_EQ(collect(near, 1).size(), 1u);
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(far.take().empty());
}

TEST_P(MiddlewarePair, MovingSubscriptionHearsItsNewTilesAndNoLongerItsOldOnes)
{
  auto w = make(GetParam().writer, "writer");
  auto r = make(GetParam().reader, "reader");
  mw::PartitionedPublisher<wire::CoordinationAck> pub(*w);
  pub.prepare("tile_0_0");
  pub.prepare("tile_5_5");
  EXPECT_EQ(pub.writers(), 2u);
  mw::MovingSubscription<wire::CoordinationAck> sub(*r, {"tile_0_0"}, 300ms);
  // Publishes `id` into `tile` until it is heard (samples sent before the match are lost).
  const auto heard = [&](std::uint32_t id, const std::string& tile) {
    wire::CoordinationAck m;
    wire::testing::fill(id, m);
    for (int k = 0; k < 100; ++k) {
      pub.publish(m, tile);
      std::this_thread::sleep_for(50ms);
      for (const auto& got : sub.take()) {
        if (got.vehicle_id == m.vehicle_id) {
          return true;
        }
      }
    }
    return false;
  };
  ASSERT_TRUE(heard(1, "tile_0_0"));
  EXPECT_TRUE(sub.set_partitions({"tile_5_5"}));
  EXPECT_FALSE(sub.set_partitions({"tile_5_5", "tile_5_5"}));
  ASSERT_TRUE(heard(2, "tile_5_5"));
  std::this_thread::sleep_for(400ms);
  sub.take();  // the old reader's handover is over: it goes
  EXPECT_EQ(sub.readers(), 1u);
  wire::CoordinationAck old;
  wire::testing::fill(3, old);
  for (int k = 0; k < 5; ++k) {
    pub.publish(old, "tile_0_0");
  }
  std::this_thread::sleep_for(300ms);
  for (const auto& got : sub.take()) {
    EXPECT_NE(got.vehicle_id, old.vehicle_id);
  }
  EXPECT_EQ(sub.changes(), 2u);
  pub.retain({"tile_5_5"});
  EXPECT_EQ(pub.writers(), 1u);
}

// The vendor's receive thread wakes a waiting loop for each sample, and not without one: a
// car answers an order, and an owner notes an ACK, between their ticks. Through a moving
// subscription too (a car's orders), whose new reader gets the same wakeup.
TEST_P(MiddlewarePair, AWakeupFiresForEverySampleAndOnlyThen)
{
  auto w = make(GetParam().writer, "writer");
  auto r = make(GetParam().reader, "reader");
  auto wakeup = std::make_shared<mw::Wakeup>();
  mw::MovingSubscription<wire::CoordinationAck> sub(*r, {"tile_0_0"}, 300ms, wakeup);
  mw::Publisher<wire::CoordinationAck> pub(*w, mw::EndpointOptions{{"tile_1_0"}});
  ASSERT_TRUE(sub.set_partitions({"tile_1_0"}));
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (pub.matched_readers() < 1 || sub.matched_writers() < 1) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "no match";
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_FALSE(wakeup->wait_until(std::chrono::steady_clock::now() + 100ms)) << "woken without a sample";
  for (std::uint32_t k = 1; k <= 3; ++k) {
    wire::CoordinationAck m;
    wire::testing::fill(k, m);
    ASSERT_TRUE(pub.publish(m));
    ASSERT_TRUE(wakeup->wait_until(std::chrono::steady_clock::now() + 5s)) << "sample " << k;
    const auto got = sub.take();
    ASSERT_EQ(got.size(), 1u) << "sample " << k;
    EXPECT_EQ(got[0].vehicle_id, k);
  }
}

TEST_P(MiddlewarePair, InvalidSamplesAreRefusedAndCounted)
{
  auto w = make(GetParam().writer, "writer");
  mw::Publisher<wire::VehicleState> pub(*w);
  wire::VehicleState bad;
  wire::testing::fill(1, bad);
  bad.v_mps = std::nan("");
  EXPECT_FALSE(pub.publish(bad));
  wire::VehicleState bad_enum;
  wire::testing::fill(2, bad_enum);
  bad_enum.state = static_cast<wire::LayerState>(42);
  EXPECT_FALSE(pub.publish(bad_enum));
  EXPECT_EQ(w->stats().at("vehicle_state").write_errors, 2u);
}

TEST_P(MiddlewarePair, InjectedDropAndLatenessMatchConfiguration)
{
  mw::FaultConfig faults;
  faults.drop = 0.3;
  faults.delay_min_ms = 20.0;
  faults.delay_max_ms = 80.0;
  faults.seed = 11;
  auto w = make(GetParam().writer, "writer");
  auto r = make(GetParam().reader, "reader", faults);
  // Reliable topic, so any loss measured is the injector's, not the transport's.
  mw::Subscription<wire::CoordinationAck> sub(*r);
  mw::Publisher<wire::CoordinationAck> pub(*w);
  ASSERT_TRUE(wait_matched(pub, sub));
  constexpr int kSamples = 2000;
  std::map<std::uint32_t, double> sent_at;
  std::map<std::uint32_t, double> got_at;
  auto drain = [&] {
    for (const auto& s : sub.take()) {
      got_at.emplace(static_cast<std::uint32_t>(s.order_seq), wall_now_s());
    }
  };
  for (int i = 0; i < kSamples; ++i) {
    wire::CoordinationAck m;
    m.vehicle_id = static_cast<std::uint32_t>(i % 400);  // many instances: no keep-last overwrite
    m.order_seq = static_cast<std::uint64_t>(i);
    sent_at[static_cast<std::uint32_t>(i)] = wall_now_s();
    ASSERT_TRUE(pub.publish(m));
    // Paced (~2.5 kHz) so the transport's own repair of overflowed socket buffers does
    // not add its own lateness to what is measured.
    if (i % 4 == 0) {
      std::this_thread::sleep_for(1ms);
    }
    drain();
  }
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < deadline) {
    drain();
    std::this_thread::sleep_for(1ms);
  }
  const auto counters = r->stats().at("ack");
  // More than sent is another writer heard on our topic: a test beside us whose domain's
  // discovery reached ours (unique_domain_id says why they are 4 apart; seen once at 4 apart
  // in CI with Fast DDS's lease at 30 s, cause not found). The domain and PID say which.
  EXPECT_EQ(counters.received, static_cast<std::uint64_t>(kSamples))
    << "transport lost (or another writer added) samples on a reliable topic; domain "
    << coopnav::testing::unique_domain_id() << ", pid " << ::getpid();
  const double loss = 1.0 - static_cast<double>(got_at.size()) / kSamples;
  EXPECT_GE(loss, 0.25);
  EXPECT_LE(loss, 0.35);
  EXPECT_EQ(counters.dropped + got_at.size(), static_cast<std::uint64_t>(kSamples));
  std::vector<double> late_ms;
  for (const auto& [seq, t] : got_at) {
    late_ms.push_back((t - sent_at[seq]) * 1000.0);
  }
  std::sort(late_ms.begin(), late_ms.end());
  ASSERT_FALSE(late_ms.empty());
  // Every sample is at least the configured minimum late: the injector's guarantee, and
  // what makes a test of "late" meaningful. The upper end also holds transport time, and
  // Fast DDS adds its own bursts of ~100 ms with many keyed instances in one process
  // (measured: p95 110 ms with no faults at all), so over DDS the window's upper end is
  // checked on the median; test_fault_injector checks it exactly, sample by sample.
  EXPECT_GE(late_ms.front(), 20.0);
  const double median = late_ms[late_ms.size() / 2];
  EXPECT_GE(median, 20.0);
  EXPECT_LE(median, 80.0) << "max " << late_ms.back();
}

INSTANTIATE_TEST_SUITE_P(AllVendorPairs, MiddlewarePair,
                         ::testing::Values(VendorPair{mw::Vendor::FastDds, mw::Vendor::FastDds},
                                           VendorPair{mw::Vendor::CycloneDds, mw::Vendor::CycloneDds},
                                           VendorPair{mw::Vendor::FastDds, mw::Vendor::CycloneDds},
                                           VendorPair{mw::Vendor::CycloneDds, mw::Vendor::FastDds}),
                         pair_name);

TEST(Middleware, UnknownProfilesFileIsAClearError)
{
  mw::ParticipantConfig pc;
  pc.vendor = mw::Vendor::FastDds;
  pc.fastdds_profiles_file = "/nonexistent/fastdds.xml";
  pc.domain_id = coopnav::testing::unique_domain_id();
  try {
    mw::make_participant(pc);
    FAIL() << "expected MiddlewareError";
  } catch (const mw::MiddlewareError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/fastdds.xml"), std::string::npos) << e.what();
  }
}

TEST(Middleware, ParseVendorListsValidNames)
{
  EXPECT_EQ(mw::parse_vendor("fastdds"), mw::Vendor::FastDds);
  EXPECT_EQ(mw::parse_vendor("cyclonedds"), mw::Vendor::CycloneDds);
  try {
    mw::parse_vendor("opendds");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fastdds, cyclonedds"), std::string::npos);
  }
}

}  // namespace
