#include "coopnav/occupancy/occupancy_grid.hpp"

#include <octomap/octomap.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace coopnav::occupancy
{
namespace
{
// Every point of the planar grid sits at this height: the centre of one layer of cells.
double layer_z(double resolution_m) { return 0.5 * resolution_m; }
}  // namespace

struct OccupancyGrid::Impl
{
  explicit Impl(const GridParams & p) : tree(p.resolution_m)
  {
    tree.setProbHit(p.prob_hit);
    tree.setProbMiss(p.prob_miss);
    tree.setClampingThresMin(p.clamp_min);
    tree.setClampingThresMax(p.clamp_max);
  }
  octomap::OcTree tree;
};

OccupancyGrid::OccupancyGrid(GridParams params)
: params_(params), impl_(std::make_unique<Impl>(params))
{
}
OccupancyGrid::~OccupancyGrid() = default;
OccupancyGrid::OccupancyGrid(OccupancyGrid &&) noexcept = default;
OccupancyGrid & OccupancyGrid::operator=(OccupancyGrid &&) noexcept = default;

void OccupancyGrid::insert(const sensing::Scan & scan)
{
  const double z = layer_z(params_.resolution_m);
  const double clear_m = params_.clear_range_m > 0.0 ? std::min(params_.clear_range_m, scan.range_m)
                                                      : scan.range_m;
  octomap::Pointcloud returns;
  octomap::Pointcloud misses;
  // Rays without a return end just beyond clear_m: with maxrange = clear_m OctoMap clears
  // them up to there and marks nothing occupied.
  for (std::size_t k = 0; k < scan.ranges_m.size(); ++k) {
    const double a = scan.heading_rad + scan.angles_rad[k];
    const double r = scan.hit[k] ? scan.ranges_m[k] : clear_m + 2.0 * params_.resolution_m;
    (scan.hit[k] ? returns : misses)
      .push_back(static_cast<float>(scan.origin.x() + r * std::cos(a)),
                 static_cast<float>(scan.origin.y() + r * std::sin(a)), static_cast<float>(z));
  }
  const octomap::point3d origin(static_cast<float>(scan.origin.x()),
                                static_cast<float>(scan.origin.y()), static_cast<float>(z));
  auto & tree = impl_->tree;
  tree.insertPointCloud(misses, origin, clear_m, /*lazy_eval=*/false, /*discretize=*/true);
  tree.insertPointCloud(returns, origin, scan.range_m, /*lazy_eval=*/false, /*discretize=*/true);
  if (params_.shadow_depth_m <= 0.0) {
    return;
  }
  for (std::size_t k = 0; k < scan.ranges_m.size(); ++k) {
    if (!scan.hit[k]) {
      continue;
    }
    const double a = scan.heading_rad + scan.angles_rad[k];
    for (double d = scan.ranges_m[k] + params_.resolution_m;
         d <= scan.ranges_m[k] + params_.shadow_depth_m; d += params_.resolution_m) {
      const double x = scan.origin.x() + d * std::cos(a);
      const double y = scan.origin.y() + d * std::sin(a);
      if (tree.search(x, y, z) == nullptr) {  // only what nobody has seen yet
        tree.updateNode(x, y, z, true, /*lazy_eval=*/true);
      }
    }
  }
  tree.updateInnerOccupancy();
}

bool OccupancyGrid::occupied(const core::Vec2 & p) const
{
  const octomap::OcTreeNode * node =
    impl_->tree.search(p.x(), p.y(), layer_z(params_.resolution_m));
  return node != nullptr && impl_->tree.isNodeOccupied(node);
}

bool OccupancyGrid::blocked(const kinematics::PlacedFootprint & body, double margin_m) const
{
  kinematics::Footprint grown = body.body;
  grown.length_m += 2.0 * margin_m;
  grown.width_m += 2.0 * margin_m;
  grown.rear_axle_offset_m += margin_m;
  const auto corners = grown.corners(body.x_m, body.y_m, body.theta_rad);
  double x0 = corners[0].x(), x1 = x0, y0 = corners[0].y(), y1 = y0;
  for (const auto & c : corners) {
    x0 = std::min(x0, c.x());
    x1 = std::max(x1, c.x());
    y0 = std::min(y0, c.y());
    y1 = std::max(y1, c.y());
  }
  const double z = layer_z(params_.resolution_m);
  const octomap::point3d lo(static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(z));
  const octomap::point3d hi(static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(z));
  auto & tree = impl_->tree;
  for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (tree.isNodeOccupied(*it) &&
        grown.contains(body.x_m, body.y_m, body.theta_rad, core::Vec2{it.getX(), it.getY()})) {
      return true;
    }
  }
  return false;
}

std::optional<std::size_t> OccupancyGrid::first_blocked(const kinematics::Trajectory & trajectory,
                                                        const kinematics::Footprint & body,
                                                        double margin_m) const
{
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    const auto & s = trajectory[k].state;
    if (blocked({body, s.x_m, s.y_m, s.theta_rad}, margin_m)) {
      return k;
    }
  }
  return std::nullopt;
}

std::size_t OccupancyGrid::occupied_cells() const
{
  std::size_t n = 0;
  auto & tree = impl_->tree;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    n += tree.isNodeOccupied(*it) ? 1 : 0;
  }
  return n;
}

void OccupancyGrid::prune_far(const core::Vec2 & p, double radius_m)
{
  // Rebuilt from the occupied cells near p: free and unknown cells block nothing, and
  // deleting nodes in place trips an assertion of OctoMap 1.9 (OcTreeDataNode children).
  auto & old = impl_->tree;
  auto fresh = std::make_unique<Impl>(params_);
  const double res = params_.resolution_m;
  const double z = layer_z(res);
  for (auto it = old.begin_leafs(), end = old.end_leafs(); it != end; ++it) {
    if (!old.isNodeOccupied(*it) || std::hypot(it.getX() - p.x(), it.getY() - p.y()) > radius_m) {
      continue;
    }
    // A pruned leaf stands for a block of equal cells: copy each cell of its layer.
    const double size = it.getSize();
    const int n = std::max(1, static_cast<int>(std::lround(size / res)));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const double x = it.getX() - 0.5 * size + (i + 0.5) * res;
        const double y = it.getY() - 0.5 * size + (j + 0.5) * res;
        fresh->tree.setNodeValue(x, y, z, it->getLogOdds(), /*lazy_eval=*/true);
      }
    }
  }
  fresh->tree.updateInnerOccupancy();
  impl_ = std::move(fresh);
}

}  // namespace coopnav::occupancy
