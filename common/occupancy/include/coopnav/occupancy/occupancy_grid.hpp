#ifndef COOPNAV__OCCUPANCY__OCCUPANCY_GRID_HPP_
#define COOPNAV__OCCUPANCY__OCCUPANCY_GRID_HPP_

#include <cstddef>
#include <memory>
#include <optional>

#include "coopnav/kinematics/car_model.hpp"
#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/sensing/range_sensor.hpp"

namespace coopnav::occupancy
{

/// Tuning of the grid. YAML keys `occupancy.*` (same names).
struct GridParams
{
  double resolution_m{0.2};   ///< cell side
  double prob_hit{0.7};       ///< OctoMap sensor model: a return makes its cell this likely occupied
  double prob_miss{0.4};      ///< ... a ray passing through makes a cell this likely (free)
  double clamp_min{0.12};     ///< probability clamping, so that a cell can change its mind quickly
  double clamp_max{0.97};
  /// Unknown cells up to this far behind a return are marked occupied: the sensor sees only
  /// the near face of a parked car or box, and a plan through its unseen back would be a
  /// collision. Later scans from elsewhere clear them if they are free. 0 = off.
  double shadow_depth_m{5.0};
  /// A ray without a return clears the cells it passes up to this distance only [m] (0 = the
  /// sensor's range); rays with a return clear up to it whatever their length. Clearing is
  /// what the insertion costs (measured, bench_escape: 8 ms a scan to 30 m, 25 ms to 50 m),
  /// and far cells matter only where something was seen.
  double clear_range_m{30.0};
};

/// \brief What the car knows of its surroundings: an OctoMap OcTree used as a planar grid
/// (every point at one height), filled by range scans with free-space ray casting
/// (octomap::OcTree::insertPointCloud: the cells a ray passes are made more likely free, its
/// end cell more likely occupied; a ray without a return clears up to the sensor range).
/// Cells never seen are unknown and do not block: the car plans with what it saw, and the
/// sensor sees the lane ahead of it. Not thread-safe.
class OccupancyGrid
{
public:
  explicit OccupancyGrid(GridParams params = {});
  ~OccupancyGrid();
  OccupancyGrid(OccupancyGrid &&) noexcept;
  OccupancyGrid & operator=(OccupancyGrid &&) noexcept;

  void insert(const sensing::Scan & scan);
  /// True if the cell holding p is known and occupied.
  bool occupied(const core::Vec2 & p) const;
  /// True if an occupied cell centre lies inside the footprint grown by margin_m.
  bool blocked(const kinematics::PlacedFootprint & body, double margin_m) const;
  /// First sample of `trajectory` whose footprint (rear axle at the state) is blocked.
  std::optional<std::size_t> first_blocked(const kinematics::Trajectory & trajectory,
                                           const kinematics::Footprint & body,
                                           double margin_m) const;
  std::size_t occupied_cells() const;
  /// Forgets cells further than radius_m from p (the grid follows the car, memory stays bounded).
  void prune_far(const core::Vec2 & p, double radius_m);
  const GridParams & params() const { return params_; }

private:
  struct Impl;
  GridParams params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::occupancy

#endif  // COOPNAV__OCCUPANCY__OCCUPANCY_GRID_HPP_
