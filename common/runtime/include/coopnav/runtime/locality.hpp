#ifndef COOPNAV__RUNTIME__LOCALITY_HPP_
#define COOPNAV__RUNTIME__LOCALITY_HPP_

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coopnav/config/config.hpp"
#include "coopnav/locality/tiling.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/map/itinerary.hpp"

namespace coopnav::runtime
{

/// Who hears whom in this run (keys locality.*, docs/ARCHITECTURE.md "Who hears whom").
struct Locality
{
  locality::Tiling tiling;
  double hearing_m{150.0};
  double lookahead_m{60.0};
};

/// nullopt when locality.tile_m is 0: every endpoint in the default partition, everybody
/// hears everybody. \throws config::ConfigError when locality.hearing_m is too short for the
/// ranges the layers look at (the car-following range, the owners' approach distance).
std::optional<Locality> load_locality(const config::Config & cfg, const map::CityMap & city);

/// Partition list of an endpoint that spans `tiles` ({} = default partition without locality).
std::vector<std::string> partitions_of(const std::optional<Locality> & loc,
                                       const std::set<locality::Tile> & tiles);

/// Partition of the orders and slot tables of one crossroad: the tile of its centre ("" = the
/// default partition without locality). Owner and vehicles derive it alike from the map.
std::string crossroad_partition(const std::optional<Locality> & loc, const map::CityMap & city,
                                std::uint32_t crossroad);

/// Partitions of the orders and slot tables of the crossroads on `itinerary` (sorted, each
/// once; {} without locality): what a vehicle reads them on.
std::vector<std::string> crossroad_partitions(const std::optional<Locality> & loc,
                                              const map::CityMap & city,
                                              const map::Itinerary & itinerary);

}  // namespace coopnav::runtime

#endif  // COOPNAV__RUNTIME__LOCALITY_HPP_
