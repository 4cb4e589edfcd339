#ifndef COOPNAV__MAP__CITY_MAP_HPP_
#define COOPNAV__MAP__CITY_MAP_HPP_

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "coopnav/core/types.hpp"
#include "coopnav/map/geometric_graph.hpp"
#include "coopnav/map/projection.hpp"
#include "coopnav/map/stop_lines.hpp"
#include "coopnav/map/street_network.hpp"
#include "coopnav/map/topological_graph.hpp"

namespace coopnav::map
{

/// Thrown when a map cannot be loaded; the message names the file (or spec) and the cause.
struct MapError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/// A piece of the street network dropped because it is not in the largest strongly connected
/// part (e.g. a one-way spur into a dead end, an island cut off by the extract's border).
struct DroppedPart
{
  std::size_t nodes{0};         ///< TG nodes in this part
  std::size_t lanes{0};         ///< lanes (TG edges) touching these nodes that were dropped
  double lane_length_m{0.0};    ///< their summed centreline length [m]
  bool attached{false};         ///< true if a dropped lane joins it to the kept network
  std::int64_t sample_osm_node{0};  ///< one OSM node id in the part (0 for generated maps)
};

/// What the loader read, kept and dropped. Counts of the kept network are at the end.
struct LoadReport
{
  std::string source;                 ///< file path or "grid:RxC[:block_m]"
  std::size_t osm_nodes{0};           ///< nodes in the file
  std::size_t osm_ways{0};            ///< ways in the file
  std::size_t drivable_ways{0};       ///< ways kept as car-drivable
  std::size_t skipped_ways{0};        ///< drivable class but unusable (reversible, < 2 located nodes)
  std::size_t missing_node_refs{0};   ///< way node refs without a location in the file
  std::size_t degenerate_streets{0};  ///< streets shorter than 1 cm, dropped
  std::size_t candidate_nodes{0};     ///< TG nodes before the connectivity filter
  std::size_t candidate_lanes{0};     ///< TG edges before the connectivity filter
  std::size_t strong_components{0};   ///< strongly connected components of the candidate TG
  std::size_t dropped_nodes{0};
  std::size_t dropped_lanes{0};
  double dropped_lane_length_m{0.0};
  std::vector<DroppedPart> dropped_parts;  ///< largest first
  // Kept network.
  std::size_t tg_nodes{0};
  std::size_t tg_edges{0};
  std::size_t crossroads{0};
  std::size_t dead_ends{0};
  std::size_t streets{0};
  std::size_t gg_nodes{0};
  std::size_t gg_edges{0};
  std::size_t gg_connectors{0};
  double lane_length_m{0.0};          ///< sum of lane centreline lengths (TgEdge::length_m) [m]
  // Geometric stop lines (CityMap::crossroad_limits), over the lanes ending at a crossroad.
  std::size_t stop_lines{0};          ///< lanes ending at a crossroad
  std::size_t stop_lines_set_back{0}; ///< of those, with stop_setback_m > 0
  std::size_t stop_lines_capped{0};   ///< of those, capped (clear of the turns only)
  std::size_t clear_points_capped{0}; ///< lanes starting at a crossroad, clearing point capped
  double max_stop_setback_m{0.0};     ///< largest stop_setback_m [m]
};

/// Axis-aligned bounds in the local frame [m].
struct BoundingBox
{
  core::Vec2 min{core::Vec2::Zero()};
  core::Vec2 max{core::Vec2::Zero()};
};

/// Parameters of the generated grid city (`grid:RxC[:block_m]`).
struct GridParams
{
  int rows{3};                 ///< crossroads along y, >= 1
  int cols{3};                 ///< crossroads along x, >= 1, rows * cols >= 2
  double block_m{100.0};       ///< distance between neighbouring crossroad centres [m]
  int lanes_per_direction{1};  ///< every street is two-way
  double lane_width_m{3.5};
};

/// The city model: Geometric Graph + Topological Graph of the largest strongly connected
/// part of the drivable network (thesis §5.1), with the geometric stop line and clearing point
/// of every lane at its crossroads for the fleet's car. Immutable; share it by const reference.
class CityMap
{
public:
  /// Computes the crossroad limits (compute_crossroad_limits) for `stop_lines` and adds their
  /// counts to `report`.
  CityMap(std::string source, GeometricGraph gg, TopologicalGraph tg, LoadReport report,
          LocalProjection projection, const StopLineParams & stop_lines = {});

  const GeometricGraph & gg() const { return gg_; }
  const TopologicalGraph & tg() const { return tg_; }
  const LoadReport & report() const { return report_; }
  std::string source() const { return source_; }
  /// Bounds of every GG node and TG node [m].
  const BoundingBox & bbox() const { return bbox_; }
  /// Local frame <-> WGS84 (generated maps are placed at Grenoble, the study's city).
  const LocalProjection & projection() const { return projection_; }
  /// Stop line at the end of TG edge `tg_edge` (at its `to` crossroad) and clearing point at its
  /// start (at its `from` crossroad). Itinerary::CrossroadPass carries them as stop_s_m /
  /// clear_s_m. \throws std::out_of_range for a bad id.
  const LaneCrossroadLimits & crossroad_limits(std::uint32_t tg_edge) const
  {
    return limits_.at(tg_edge);
  }
  /// The car and margins the limits were computed for.
  const StopLineParams & stop_line_params() const { return stop_line_params_; }

private:
  std::string source_;
  GeometricGraph gg_;
  TopologicalGraph tg_;
  LoadReport report_;
  LocalProjection projection_;
  BoundingBox bbox_;
  StopLineParams stop_line_params_;
  std::vector<LaneCrossroadLimits> limits_;  // by TG edge
};

/// Loads a city from `spec`: "grid:RxC", "grid:RxC:block_m", or a path to .osm, .osm.gz,
/// .osm.bz2 or .osm.pbf. Deterministic: the same input gives the same ids.
/// `stop_lines`: the fleet's car, for the crossroad limits.
/// \throws MapError naming the spec/file and the cause (missing/unreadable file, bad XML,
///   not OSM, no car-drivable road, no strongly connected network, malformed grid spec).
CityMap load_city(const std::string & spec, const StopLineParams & stop_lines = {});

/// Builds the generated grid city. \throws MapError on invalid parameters.
CityMap make_grid_city(const GridParams & params, const StopLineParams & stop_lines = {});

/// Builds GG + TG from a street network: keeps the largest strongly connected part, sets lane
/// ends back at crossroads, offsets lanes (right-hand traffic) and adds crossroad connectors.
/// `report` carries the reader's counts in; the builder fills in the rest.
/// \throws MapError (message starts with `source`) if nothing strongly connected remains.
CityMap build_city(const StreetNetwork & network, const std::string & source,
                   const LocalProjection & projection, LoadReport report = {},
                   const StopLineParams & stop_lines = {});

}  // namespace coopnav::map

#endif  // COOPNAV__MAP__CITY_MAP_HPP_
