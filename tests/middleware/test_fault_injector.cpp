// The fault decisions alone, without DDS: rates, lateness window, duplicates, reordering.
#include <gtest/gtest.h>

#include <any>

#include "coopnav/middleware/fault.hpp"

namespace
{

using coopnav::mw::FaultConfig;
using coopnav::mw::FaultInjector;
using coopnav::mw::TopicCounters;

std::vector<std::any> batch_of(int first, int n)
{
  std::vector<std::any> b;
  for (int i = 0; i < n; ++i) {
    b.emplace_back(first + i);
  }
  return b;
}

TEST(FaultInjector, DropRateMatchesProbability)
{
  FaultConfig cfg;
  cfg.drop = 0.3;
  cfg.seed = 7;
  FaultInjector inj(cfg, 0);
  TopicCounters c;
  std::size_t delivered = 0;
  for (int i = 0; i < 100; ++i) {
    auto b = batch_of(i * 30, 30);
    inj.process(b, i * 0.01, c);
    delivered += b.size();
  }
  const double loss = 1.0 - static_cast<double>(delivered) / 3000.0;
  EXPECT_GT(loss, 0.25);
  EXPECT_LT(loss, 0.35);
  EXPECT_EQ(c.dropped, 3000u - delivered);
}

TEST(FaultInjector, DelayStaysInsideWindowAndKeepsEverySample)
{
  FaultConfig cfg;
  cfg.delay_min_ms = 100.0;
  cfg.delay_max_ms = 300.0;
  FaultInjector inj(cfg, 1);
  TopicCounters c;
  std::map<int, double> sent_at;
  std::map<int, double> got_at;
  for (int step = 0; step < 1000; ++step) {
    const double now = step * 0.001;
    std::vector<std::any> b;
    if (step < 500) {
      b = batch_of(step, 1);
      sent_at[step] = now;
    }
    inj.process(b, now, c);
    for (auto& s : b) {
      got_at[std::any_cast<int>(s)] = now;
    }
  }
  ASSERT_EQ(got_at.size(), 500u);
  for (const auto& [id, t] : got_at) {
    const double late_ms = (t - sent_at[id]) * 1000.0;
    EXPECT_GE(late_ms, 100.0 - 1e-6) << id;
    EXPECT_LE(late_ms, 300.0 + 1.0 + 1e-6) << id;  // +1 poll step
  }
  EXPECT_EQ(c.delayed, 500u);
}

TEST(FaultInjector, DuplicatesAndReorderingAreCountedAndNothingIsLost)
{
  FaultConfig cfg;
  cfg.duplicate = 0.1;
  cfg.reorder = 0.1;
  FaultInjector inj(cfg, 2);
  TopicCounters c;
  std::vector<int> out;
  for (int i = 0; i < 200; ++i) {
    auto b = batch_of(i * 10, 10);
    inj.process(b, i * 0.01, c);
    for (auto& s : b) {
      out.push_back(std::any_cast<int>(s));
    }
  }
  std::vector<std::any> flush;
  inj.process(flush, 10.0, c);
  for (auto& s : flush) {
    out.push_back(std::any_cast<int>(s));
  }
  EXPECT_EQ(inj.held(), 0u);
  EXPECT_EQ(out.size(), 2000u + c.duplicated);
  EXPECT_GT(c.duplicated, 100u);
  EXPECT_GT(c.reordered, 100u);
  std::size_t inversions = 0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    inversions += out[i] < out[i - 1] ? 1 : 0;
  }
  EXPECT_GT(inversions, 50u);
}

// Reordering applies to late samples as well: with every sample delayed (the soak's 0-300 ms)
// some are still held back behind the next one once due, and none is lost.
TEST(FaultInjector, LateSamplesAreReorderedToo)
{
  FaultConfig cfg;
  cfg.delay_min_ms = 0.0;
  cfg.delay_max_ms = 300.0;
  cfg.reorder = 0.05;
  FaultInjector inj(cfg, 4);
  TopicCounters c;
  std::size_t delivered = 0;
  for (int i = 0; i < 400; ++i) {
    auto b = batch_of(i, 1);
    inj.process(b, i * 0.05, c);
    delivered += b.size();
  }
  std::vector<std::any> flush;
  inj.process(flush, 100.0, c);
  delivered += flush.size();
  EXPECT_EQ(inj.held(), 0u);
  EXPECT_EQ(delivered, 400u);
  EXPECT_EQ(c.delayed, 400u);
  EXPECT_GT(c.reordered, 5u);
}

TEST(FaultInjector, SameSeedSameDecisions)
{
  FaultConfig cfg;
  cfg.drop = 0.5;
  FaultInjector a(cfg, 3);
  FaultInjector b(cfg, 3);
  TopicCounters ca;
  TopicCounters cb;
  auto ba = batch_of(0, 500);
  auto bb = batch_of(0, 500);
  a.process(ba, 0.0, ca);
  b.process(bb, 0.0, cb);
  ASSERT_EQ(ba.size(), bb.size());
  for (std::size_t i = 0; i < ba.size(); ++i) {
    EXPECT_EQ(std::any_cast<int>(ba[i]), std::any_cast<int>(bb[i]));
  }
}

TEST(FaultConfig, AppliesOnlyToListedTopics)
{
  FaultConfig cfg;
  EXPECT_FALSE(cfg.applies_to("order"));
  cfg.drop = 0.1;
  EXPECT_TRUE(cfg.applies_to("order"));
  cfg.topics = {"vehicle_state"};
  EXPECT_FALSE(cfg.applies_to("order"));
  EXPECT_TRUE(cfg.applies_to("vehicle_state"));
}

}  // namespace
