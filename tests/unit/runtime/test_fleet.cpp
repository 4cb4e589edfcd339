// load_fleet: the trips every process derives from the configuration, fleet.trips included;
// a bad pin stops the process with one line naming the entry of fleet.trips.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#include "coopnav/runtime/fleet.hpp"

namespace rt = coopnav::runtime;
using coopnav::config::Config;
using coopnav::config::ConfigError;

namespace
{

std::string load_error(const std::vector<std::string> & sets)
{
  try {
    rt::load_fleet(Config::load({}, sets));
  } catch (const ConfigError & e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(LoadFleet, PinnedTripsFromConfig)
{
  const auto fleet = rt::load_fleet(Config::load(
    {}, {"map=grid:3x3", "fleet.vehicles=3", "fleet.trips=[3-4-5, 1-4-7]"}));
  ASSERT_EQ(fleet.trips.size(), 3u);
  EXPECT_EQ(fleet.trips[0].route.nodes, (std::vector<std::uint32_t>{3, 4, 5}));
  EXPECT_EQ(fleet.trips[1].route.nodes, (std::vector<std::uint32_t>{1, 4, 7}));
  // The third is drawn, as it is without pins.
  const auto drawn = rt::load_fleet(Config::load({}, {"map=grid:3x3", "fleet.vehicles=3"}));
  EXPECT_EQ(fleet.trips[2].route.nodes, drawn.trips[2].route.nodes);
  EXPECT_EQ(fleet.trips[2].route.edges, drawn.trips[2].route.edges);
}

TEST(LoadFleet, BadPinsNameTheEntry)
{
  EXPECT_EQ(load_error({"map=grid:3x3", "fleet.vehicles=2", "fleet.trips=[3-4-5, 1-x-7]"}),
            "fleet.trips[1] '1-x-7': expected TG node ids joined by '-', e.g. 3-4-5");
  EXPECT_EQ(load_error({"map=grid:3x3", "fleet.vehicles=2", "fleet.trips=[0-4-8]"}),
            "fleet.trips[0] (0-4-8): no lane from node 0 to node 4 on grid:3x3");
  EXPECT_EQ(load_error({"map=grid:3x3", "fleet.vehicles=1", "fleet.trips=[3-4-5, 1-4-7]"}),
            "fleet.trips: 2 pinned trips for 1 vehicles (fleet.vehicles)");
  // Not a list: refused by the schema before any map is loaded.
  EXPECT_THROW(Config::load({}, {"fleet.trips=3-4-5"}), ConfigError);
}

// The owners tick between the vehicles' ticks (infrastructure.tick_phase): the ticks of a
// phase fall that fraction of a period after the multiples of the period, one period apart.
TEST(SimTicker, TicksAtItsPhaseOfThePeriod)
{
  // Sim time runs ten times faster than wall time here: five 20 Hz ticks take 25 ms.
  const coopnav::core::SimClock clock(coopnav::core::SimClock::wall_now_unix_s(), 10.0);
  for (const double phase : {0.0, 0.25, 0.5}) {
    rt::SimTicker ticker(clock, 20.0, phase);
    double before = ticker.next();
    for (int k = 0; k < 5; ++k) {
      const double t = ticker.next();
      EXPECT_NEAR(t - before, 0.05, 1e-9);
      const double in_period = t / 0.05 - std::floor(t / 0.05 + 1e-9);
      EXPECT_NEAR(in_period, phase, 1e-6) << "tick at t=" << t;
      before = t;
    }
  }
  EXPECT_THROW(rt::SimTicker(clock, 20.0, 1.0), std::invalid_argument);
  EXPECT_THROW(rt::SimTicker(clock, 20.0, -0.1), std::invalid_argument);
}

TEST(SimTicker, RecordsWhenItFellBehind)
{
  // 20 Hz ticks at ten times wall speed are 5 ms apart: a 40 ms nap is 8 periods late.
  const coopnav::core::SimClock clock(coopnav::core::SimClock::wall_now_unix_s(), 10.0);
  rt::SimTicker ticker(clock, 20.0);
  ticker.next();
  EXPECT_TRUE(ticker.misses().empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(40));
  const double late_tick = ticker.next();
  ASSERT_EQ(ticker.misses().size(), 1u);
  EXPECT_GE(ticker.misses()[0].ticks, 6u);  // not 8 exactly: the nap may oversleep
  EXPECT_EQ(ticker.misses()[0].ticks, ticker.missed());
  EXPECT_LE(ticker.misses()[0].at_s, late_tick);
  EXPECT_EQ(ticker.missed_before_start(), 0u);
}

// A sample that calls for an answer (an order, an ACK) ends the wait for the tick at once,
// and the tick stays due: the loop answers between its ticks without losing one.
TEST(SimTicker, AWakeupEndsTheWaitAndTheTickStaysDue)
{
  const coopnav::core::SimClock clock(coopnav::core::SimClock::wall_now_unix_s(), 1.0);
  rt::SimTicker ticker(clock, 2.0);  // 500 ms periods: room for a loaded machine
  coopnav::mw::Wakeup wakeup;
  const double before = ticker.next();
  const auto t0 = std::chrono::steady_clock::now();
  std::thread sender([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    wakeup.notify();
  });
  const auto woken = ticker.next_or(wakeup);
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sender.join();
  EXPECT_FALSE(woken.has_value());
  EXPECT_LT(waited_s, 0.4);  // not the rest of the period
  EXPECT_GE(waited_s, 0.009);
  // A notify while nobody waits is kept for the next wait.
  wakeup.notify();
  EXPECT_FALSE(ticker.next_or(wakeup).has_value());
  const auto tick = ticker.next_or(wakeup);
  ASSERT_TRUE(tick.has_value());
  EXPECT_NEAR(*tick - before, 0.5, 1e-9);
  EXPECT_GE(clock.now_s(), *tick - 1e-3);
}

TEST(SimTicker, CountsTheTicksSkippedBeforeSimTimeZeroApart)
{
  // Sim time 0 is 30 ms of wall time from now at ten times wall speed: t starts at -0.3 s.
  // A 50 ms nap from t = -0.3 s (six 5 ms periods before 0, four after) straddles the start.
  const coopnav::core::SimClock clock(coopnav::core::SimClock::wall_now_unix_s() + 0.03, 10.0);
  rt::SimTicker ticker(clock, 20.0);
  ticker.next();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ticker.next();
  ASSERT_EQ(ticker.misses().size(), 1u);
  EXPECT_EQ(ticker.missed() + ticker.missed_before_start(), ticker.misses()[0].ticks);
  EXPECT_GE(ticker.missed_before_start(), 4u);  // the first tick may come a period late
  EXPECT_LE(ticker.missed_before_start(), 6u);
  EXPECT_GE(ticker.missed(), 1u);
}
