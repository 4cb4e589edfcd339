// crossroad_partition(s): the owner writes a crossroad's orders and slot tables into one tile's
// partition, each vehicle reads the tiles of the crossroads on its itinerary. The two sides
// compute them apart, from the map alone; a car that missed its crossroad's partition would
// never be ordered, so every pass of every trip is checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "coopnav/map/itinerary.hpp"
#include "coopnav/runtime/fleet.hpp"
#include "coopnav/runtime/locality.hpp"

namespace rt = coopnav::runtime;
using coopnav::config::Config;

TEST(CrossroadPartitions, EveryCrossroadOfAnItineraryIsReadWhereItsOwnerWrites)
{
  // 150 m blocks in 200 m tiles: the crossroads of a 4x4 grid fall into several tiles.
  const auto cfg = Config::load({}, {"map=grid:4x4:150", "fleet.vehicles=12", "locality.tile_m=200"});
  const auto fleet = rt::load_fleet(cfg);
  const auto loc = rt::load_locality(cfg, *fleet.city);
  ASSERT_TRUE(loc);
  std::set<std::string> written;
  int passes = 0;
  for (const auto & trip : fleet.trips) {
    const coopnav::map::Itinerary itinerary(*fleet.city, trip.route);
    const auto read = rt::crossroad_partitions(loc, *fleet.city, itinerary);
    EXPECT_TRUE(std::is_sorted(read.begin(), read.end()));
    EXPECT_EQ(std::adjacent_find(read.begin(), read.end()), read.end()) << "each partition once";
    std::set<std::string> needed;
    for (const auto & pass : itinerary.crossroads()) {
      const auto p = rt::crossroad_partition(loc, *fleet.city, pass.node);
      EXPECT_EQ(p.rfind("tile_", 0), 0u) << p;
      needed.insert(p);
      written.insert(p);
      ++passes;
    }
    // Exactly the tiles of its crossroads: no more, or it would read other cars' orders.
    EXPECT_EQ(std::set<std::string>(read.begin(), read.end()), needed) << "vehicle " << trip.vehicle_id;
  }
  EXPECT_GT(passes, 12);
  EXPECT_GT(written.size(), 1u) << "the trips cross crossroads of more than one tile";
}

TEST(CrossroadPartitions, WithoutLocalityEverythingIsInTheDefaultPartition)
{
  const auto cfg = Config::load({}, {"map=grid:3x3", "fleet.vehicles=2", "locality.tile_m=0"});
  const auto fleet = rt::load_fleet(cfg);
  const auto loc = rt::load_locality(cfg, *fleet.city);
  ASSERT_FALSE(loc);
  const coopnav::map::Itinerary itinerary(*fleet.city, fleet.trips[0].route);
  ASSERT_FALSE(itinerary.crossroads().empty());
  EXPECT_EQ(rt::crossroad_partition(loc, *fleet.city, itinerary.crossroads()[0].node), "");
  EXPECT_TRUE(rt::crossroad_partitions(loc, *fleet.city, itinerary).empty());
}
