#ifndef COOPNAV__RUNTIME__LOCALITY_HPP_
#define COOPNAV__RUNTIME__LOCALITY_HPP_

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "coopnav/config/config.hpp"
#include "coopnav/locality/tiling.hpp"
#include "coopnav/map/city_map.hpp"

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

}  // namespace coopnav::runtime

#endif  // COOPNAV__RUNTIME__LOCALITY_HPP_
