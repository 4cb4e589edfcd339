#ifndef COOPNAV__MAP__GEOJSON_HPP_
#define COOPNAV__MAP__GEOJSON_HPP_

#include <ostream>
#include <string>

#include "coopnav/map/city_map.hpp"

namespace coopnav::map
{

/// Writes the city as a GeoJSON FeatureCollection (RFC 7946, WGS84 lon/lat):
/// one LineString per lane (properties: kind "lane", tg_edge, from, to, street, highway,
/// width_m, length_m, forward), one per connector (kind "connector", tg_node), one Point per
/// TG node (kind "crossroad" or "dead_end", id, osm_id, radius_m). Local x/y are recoverable
/// through the top-level "origin" member (lat/lon of the local frame's origin).
void write_geojson(const CityMap & city, std::ostream & out);
std::string to_geojson(const CityMap & city);

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__GEOJSON_HPP_
