#include <gtest/gtest.h>

#include "coopnav/vehicle/discovery_gate.hpp"

namespace
{
using coopnav::vehicle::DiscoveryGate;
using coopnav::vehicle::DiscoveryGateParams;

constexpr DiscoveryGateParams kParams{5.0, 2.0, 30.0};

// Feeds the gate counts every 0.1 s until it opens; returns when (or -1 if not by `until_s`).
template <class Counts>
double opens_at(DiscoveryGate & gate, Counts counts, double until_s = 60.0)
{
  for (int i = 0; i * 0.1 <= until_s; ++i) {
    const double t = i * 0.1;
    const auto [w, r] = counts(t);
    if (gate.update(t, w, r)) {
      return t;
    }
  }
  return -1.0;
}
}  // namespace

TEST(DiscoveryGate, OpensAtTheMinimumWhenDiscoveryWasQuick)
{
  DiscoveryGate gate(kParams);
  const double t = opens_at(gate, [](double t) { return std::pair{t < 1.0 ? 3 : 12, t < 1.5 ? 0 : 9}; });
  EXPECT_NEAR(t, 5.0, 1e-9);
  EXPECT_FALSE(gate.timed_out());
  EXPECT_EQ(gate.matched_writers(), 12);
  EXPECT_EQ(gate.matched_readers(), 9);
  EXPECT_NEAR(gate.last_match_s(), 1.5, 1e-9);
}

TEST(DiscoveryGate, WaitsWhileEndpointsKeepMatching)
{
  // As in run k11d: an endpoint still matches after the minimum (the car behind, 7 s after).
  DiscoveryGate gate(kParams);
  const double t = opens_at(gate, [](double t) { return std::pair{t < 4.5 ? 5 : (t < 6.2 ? 8 : 9), 4}; });
  EXPECT_NEAR(t, 6.2 + 2.0, 1e-6);
  EXPECT_FALSE(gate.timed_out());
  EXPECT_EQ(gate.matched_writers(), 9);
}

TEST(DiscoveryGate, AGrowingReaderCountAlsoHolds)
{
  DiscoveryGate gate(kParams);
  const double t = opens_at(gate, [](double t) { return std::pair{4, static_cast<int>(t / 1.0)}; }, 20.0);
  EXPECT_LT(t, 0.0) << "readers still matching every second";
}

TEST(DiscoveryGate, FallingCountsAreNotNews)
{
  // Processes that end take their endpoints with them; that says nothing of an unheard car.
  DiscoveryGate gate(kParams);
  const double t = opens_at(gate, [](double t) { return std::pair{20 - static_cast<int>(t), 10}; });
  EXPECT_NEAR(t, 5.0, 1e-9);
}

TEST(DiscoveryGate, ANewMatchAfterAFallCounts)
{
  DiscoveryGate gate(kParams);
  // 6 -> 5 at 3 s (one left), back to 6 at 4.5 s (another came): news at 4.5 s.
  const double t = opens_at(gate, [](double t) { return std::pair{t < 3.0 ? 6 : (t < 4.5 ? 5 : 6), 2}; });
  EXPECT_NEAR(t, 6.5, 1e-6);
}

TEST(DiscoveryGate, OpensAtTheBoundWhileStillMatching)
{
  DiscoveryGate gate(kParams);
  const double t = opens_at(gate, [](double t) { return std::pair{static_cast<int>(t), 0}; });
  EXPECT_NEAR(t, 30.0, 1e-6);
  EXPECT_TRUE(gate.timed_out());
  EXPECT_TRUE(gate.update(31.0, 100, 100)) << "stays open";
}
