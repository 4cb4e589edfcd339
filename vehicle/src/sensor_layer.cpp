#include "coopnav/vehicle/sensor_layer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace coopnav::vehicle
{
namespace
{

constexpr double kSearchStepM = 0.5;     // blocked test every this much corridor
constexpr double kSearchBeyondM = 40.0;  // a blockage longer than this is open-ended
constexpr double kWorkspaceMarginM = 5.0;

}  // namespace

SensorLayer::SensorLayer(const kinematics::CarParams & car, const SensorLayerParams & params,
                         std::vector<sensing::Shape> world, std::uint64_t seed)
: car_(car),
  body_(kinematics::Footprint::from(car)),
  params_(params),
  world_(std::move(world)),
  sensor_(params.sensor),
  grid_(params.grid),
  planner_(car, params.escape),
  rng_(static_cast<std::mt19937::result_type>(seed))
{
}

bool SensorLayer::sense(const kinematics::State & car, double now_s)
{
  if (now_s < next_scan_s_) {
    return false;
  }
  next_scan_s_ = now_s + 1.0 / params_.sensor.rate_hz;
  const double ahead = car_.length_m - car_.rear_axle_offset_m;
  const core::Vec2 eye =
    car.position() + ahead * core::Vec2{std::cos(car.theta_rad), std::sin(car.theta_rad)};
  std::vector<sensing::Shape> near;
  for (const auto & s : world_) {
    const double reach = params_.sensor.range_m + std::hypot(s.body.length_m, s.body.width_m);
    if ((s.body.centre(s.x_m, s.y_m, s.theta_rad) - eye).norm() <= reach) {
      near.push_back(s);
    }
  }
  if (near.empty()) {
    return false;
  }
  grid_.insert(sensor_.scan(eye, car.theta_rad, near, rng_));
  ++scans_;
  grid_.prune_far(car.position(), params_.keep_radius_m);
  return true;
}

bool SensorLayer::pose_blocked(double x_m, double y_m, double theta_rad, double margin_m) const
{
  return grid_.blocked({body_, x_m, y_m, theta_rad}, margin_m);
}

std::optional<Blockage> SensorLayer::blockage(const tiji::Corridor & corridor, double cs_from_m,
                                              double cs_to_m) const
{
  if (grid_.occupied_cells() == 0) {
    return std::nullopt;
  }
  const auto blocked_at = [&](double cs) {
    const core::Vec2 p = corridor.position(cs);
    return pose_blocked(p.x(), p.y(), corridor.heading_rad(cs), params_.body_margin_m);
  };
  for (double cs = cs_from_m; cs <= cs_to_m; cs += kSearchStepM) {
    if (!blocked_at(cs)) {
      continue;
    }
    Blockage b;
    b.begin_cs_m = cs;
    b.end_cs_m = cs;
    b.open_ended = true;
    for (double e = cs + kSearchStepM; e <= cs + kSearchBeyondM; e += kSearchStepM) {
      if (!blocked_at(e)) {
        b.open_ended = false;
        break;
      }
      b.end_cs_m = e;
    }
    return b;
  }
  return std::nullopt;
}

bool SensorLayer::blocked(const kinematics::Trajectory & trajectory, std::size_t from,
                          double margin_m) const
{
  for (std::size_t i = from; i < trajectory.size(); ++i) {
    const auto & s = trajectory[i].state;
    if (pose_blocked(s.x_m, s.y_m, s.theta_rad, margin_m)) {
      return true;
    }
  }
  return false;
}

escape::EscapeResult SensorLayer::plan_escape(const kinematics::State & start,
                                              const tiji::Corridor & corridor, double start_cs_m,
                                              double goal_cs_m, double stretch_m)
{
  escape::EscapeProblem pb;
  pb.start = start;
  const core::Vec2 g = corridor.position(goal_cs_m);
  pb.goal = {g.x(), g.y(), corridor.heading_rad(goal_cs_m), 0.0,
             std::min(car_.v_max_mps, std::max(2.0, start.v_mps))};
  pb.goal_along_m = stretch_m;
  // The workspace: the corridor from the start to the end of the goal stretch, widened.
  const double lo = start_cs_m - kWorkspaceMarginM;
  const double hi = goal_cs_m + stretch_m + kWorkspaceMarginM;
  const double grow = std::max(params_.left_m, params_.right_m) + kWorkspaceMarginM;
  pb.x_min_m = pb.y_min_m = 1e300;
  pb.x_max_m = pb.y_max_m = -1e300;
  for (double cs = lo; cs <= hi + kSearchStepM; cs += kSearchStepM) {
    const core::Vec2 p = corridor.position(std::min(cs, hi));
    pb.x_min_m = std::min(pb.x_min_m, p.x() - grow);
    pb.x_max_m = std::max(pb.x_max_m, p.x() + grow);
    pb.y_min_m = std::min(pb.y_min_m, p.y() - grow);
    pb.y_max_m = std::max(pb.y_max_m, p.y() + grow);
  }
  const double ahead = car_.length_m - car_.rear_axle_offset_m;
  const double margin =
    pose_blocked(start.x_m, start.y_m, start.theta_rad, params_.body_margin_m)
      ? params_.abort_margin_m  // a car already close to the obstacle (an escape replaced mid-way)
      : params_.body_margin_m;
  pb.is_valid = [&, lo, hi, ahead, margin](double x, double y, double theta) {
    // Rear axle and front bumper within the road either side of the lane centre.
    const core::Vec2 rear{x, y};
    const core::Vec2 front = rear + ahead * core::Vec2{std::cos(theta), std::sin(theta)};
    for (const auto & p : {rear, front}) {
      const auto q = corridor.project(p, lo - 10.0, hi + 10.0);
      if (q.lateral_m > params_.left_m || q.lateral_m < -params_.right_m) {
        return false;
      }
    }
    return !pose_blocked(x, y, theta, margin);
  };
  const auto t0 = std::chrono::steady_clock::now();
  escape::EscapeResult r = planner_.solve(pb);
  escape_ms_.push_back(
    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return r;
}

}  // namespace coopnav::vehicle
