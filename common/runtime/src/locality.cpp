#include "coopnav/runtime/locality.hpp"

#include <spdlog/fmt/fmt.h>

namespace coopnav::runtime
{
namespace
{
// The onboard car-following range (vehicle::OnboardParams::follow_range_m) plus a car length:
// a vehicle must hear the car it may follow.
constexpr double kFollowRangeM = 85.0;
}  // namespace

std::optional<Locality> load_locality(const config::Config & cfg, const map::CityMap & city)
{
  const double tile_m = cfg.get_double("locality.tile_m");
  if (tile_m <= 0.0) {
    return std::nullopt;
  }
  const double hearing_m = cfg.get_double("locality.hearing_m");
  const double approach_m = cfg.get_double("infrastructure.approach_distance_m");
  if (hearing_m < kFollowRangeM || hearing_m < approach_m) {
    throw config::ConfigError(fmt::format(
      "locality.hearing_m: {:g} m is shorter than what the layers look at (car following {:g} m, "
      "infrastructure.approach_distance_m {:g} m)",
      hearing_m, kFollowRangeM, approach_m));
  }
  return Locality{locality::Tiling(city.bbox(), tile_m), hearing_m,
                  cfg.get_double("locality.lookahead_m")};
}

std::vector<std::string> partitions_of(const std::optional<Locality> & loc,
                                       const std::set<locality::Tile> & tiles)
{
  return loc ? locality::Tiling::partitions(tiles) : std::vector<std::string>{};
}

namespace
{
locality::Tile crossroad_tile(const Locality & loc, const map::CityMap & city, std::uint32_t crossroad)
{
  return loc.tiling.tile_of(city.tg().node(crossroad).position);
}
}  // namespace

std::string crossroad_partition(const std::optional<Locality> & loc, const map::CityMap & city,
                                std::uint32_t crossroad)
{
  return loc ? locality::Tiling::partition(crossroad_tile(*loc, city, crossroad)) : std::string{};
}

std::vector<std::string> crossroad_partitions(const std::optional<Locality> & loc,
                                              const map::CityMap & city,
                                              const map::Itinerary & itinerary)
{
  std::set<locality::Tile> tiles;
  if (loc) {
    for (const auto & pass : itinerary.crossroads()) {
      tiles.insert(crossroad_tile(*loc, city, pass.node));
    }
  }
  return partitions_of(loc, tiles);
}

}  // namespace coopnav::runtime
