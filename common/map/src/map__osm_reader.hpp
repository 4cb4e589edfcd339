// Private: OSM file -> street network (libosmium).
#ifndef COOPNAV__MAP__SRC__MAP__OSM_READER_HPP_
#define COOPNAV__MAP__SRC__MAP__OSM_READER_HPP_

#include <string>

#include "coopnav/map/city_map.hpp"
#include "coopnav/map/street_network.hpp"

namespace coopnav::map::detail
{

/// Reads the car-drivable ways of `path` and joins them into streets between crossroads.
/// Fills the reader counts of `report` and sets `projection` to the extract's centre.
/// \throws MapError naming `path` and the cause.
StreetNetwork read_osm(const std::string & path, LoadReport & report, LocalProjection & projection);

}  // namespace coopnav::map::detail

#endif  // COOPNAV__MAP__SRC__MAP__OSM_READER_HPP_
