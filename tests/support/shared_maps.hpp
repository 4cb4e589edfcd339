// The real OSM maps of ../shared/maps (ODbL, "© OpenStreetMap contributors"): present in CI,
// absent from a user's clone, where tests needing them must report SKIPPED.
#ifndef COOPNAV__TESTS__SUPPORT__SHARED_MAPS_HPP_
#define COOPNAV__TESTS__SUPPORT__SHARED_MAPS_HPP_

#include <filesystem>
#include <string>

namespace coopnav::testing
{

/// Path of a shared map, or "" if ../shared/maps (SHARED_MAPS_DIR) does not have it.
inline std::string shared_map(const std::string & name)
{
  const std::filesystem::path p = std::filesystem::path(SHARED_MAPS_DIR) / name;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

}  // namespace coopnav::testing

#endif  // COOPNAV__TESTS__SUPPORT__SHARED_MAPS_HPP_
