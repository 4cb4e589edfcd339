// load_fleet: the trips every process derives from the configuration, fleet.trips included;
// a bad pin stops the process with one line naming the entry of fleet.trips.
#include <gtest/gtest.h>

#include <string>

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
