#include "coopnav/observer/collision_monitor.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/core/angles.hpp"
#include "coopnav/kinematics/footprint.hpp"

namespace coopnav::observer
{

namespace
{

kinematics::PlacedFootprint footprint_of(const wire::VehicleState & st, double x_m, double y_m,
                                         double theta_rad)
{
  // States give the footprint centre: a rear-axle offset of half the length centres it.
  return {kinematics::Footprint{st.length_m, st.width_m, 0.5 * st.length_m}, x_m, y_m, theta_rad};
}

// Poses between two states of one car closer than this are interpolated [m].
constexpr double kSweepStepM = 0.25;
// ... when the states are at most this far apart in time: over a longer silence the car's way
// is unknown [s].
constexpr double kSweepMaxGapS = 2.0;

}  // namespace

bool CollisionMonitor::update(const wire::VehicleState & state)
{
  auto it = latest_.find(state.vehicle_id);
  if (it != latest_.end() && state.seq <= it->second.seq) {
    return false;
  }
  if (!obstacles_.empty()) {
    test_static(it != latest_.end() ? &it->second : nullptr, state);
  }
  latest_[state.vehicle_id] = state;
  return true;
}

void CollisionMonitor::test_static(const wire::VehicleState * previous,
                                   const wire::VehicleState & state)
{
  auto & touching = touching_[state.vehicle_id];
  if (state.state == wire::LayerState::STATE_END) {
    touching.clear();
    return;
  }
  // Obstacles do not move: each pose is exact at its own stamp, and the way between two states
  // of the car is swept, none of it extrapolated (a stale state moved on straight ahead puts a
  // turning car where it never was).
  const bool sweep = previous && previous->state != wire::LayerState::STATE_END &&
                     state.stamp_s - previous->stamp_s <= kSweepMaxGapS;
  const double dx = sweep ? state.x_m - previous->x_m : 0.0;
  const double dy = sweep ? state.y_m - previous->y_m : 0.0;
  const double dtheta = sweep ? core::angle_diff(state.theta_rad, previous->theta_rad) : 0.0;
  const int steps = sweep ? std::max(1, static_cast<int>(std::ceil(std::hypot(dx, dy) / kSweepStepM))) : 1;
  std::set<std::uint32_t> at_last_pose;
  for (int k = 1; k <= steps; ++k) {
    const double back = 1.0 - static_cast<double>(k) / steps;  // 0 at the state itself
    const double x = state.x_m - back * dx;
    const double y = state.y_m - back * dy;
    const double theta = state.theta_rad - back * dtheta;
    const double t = state.stamp_s - (sweep ? back * (state.stamp_s - previous->stamp_s) : 0.0);
    const kinematics::PlacedFootprint fp = footprint_of(state, x, y, theta);
    const double m2 = 2.0 * margin_m_;  // bounding circles of the grown rectangles
    for (std::size_t i = 0; i < obstacles_.size(); ++i) {
      const auto & o = obstacles_[i];
      const core::Vec2 oc = o.body.centre(o.x_m, o.y_m, o.theta_rad);
      const double reach = 0.5 * std::hypot(fp.body.length_m + m2, fp.body.width_m + m2) +
                           0.5 * std::hypot(o.body.length_m + m2, o.body.width_m + m2);
      if (std::hypot(x - oc.x(), y - oc.y()) > reach || !kinematics::footprints_overlap(fp, o, margin_m_)) {
        continue;
      }
      const auto id = static_cast<std::uint32_t>(i);
      if (k == steps) {
        at_last_pose.insert(id);
      }
      if (touching.insert(id).second) {  // one collision however long the contact lasts
        const StaticCollision c{t, state.vehicle_id, id, x, y,
                                state.kind == wire::VehicleKind::KIND_AGENT};
        static_started_.push_back(c);
        static_all_.push_back(c);
      }
    }
  }
  touching = std::move(at_last_pose);
}

std::vector<StaticCollision> CollisionMonitor::take_static_started()
{
  std::vector<StaticCollision> out;
  out.swap(static_started_);
  return out;
}

std::vector<Collision> CollisionMonitor::check(double t_s)
{
  struct Body
  {
    const wire::VehicleState * state;
    kinematics::PlacedFootprint fp;
  };
  std::vector<Body> bodies;
  for (const auto & [id, st] : latest_) {
    if (st.state == wire::LayerState::STATE_END || t_s - st.stamp_s > max_age_s_) {
      continue;
    }
    const double dt = std::max(0.0, t_s - st.stamp_s);
    bodies.push_back({&st, footprint_of(st, st.x_m + st.v_mps * dt * std::cos(st.theta_rad),
                                        st.y_m + st.v_mps * dt * std::sin(st.theta_rad),
                                        st.theta_rad)});
  }
  on_road_ = bodies.size();
  max_on_road_ = std::max(max_on_road_, on_road_);
  std::vector<Collision> started;
  std::set<std::pair<std::uint32_t, std::uint32_t>> now_overlapping;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    for (std::size_t j = i + 1; j < bodies.size(); ++j) {
      const auto & a = bodies[i];
      const auto & b = bodies[j];
      const double m2 = 2.0 * margin_m_;  // bounding circles of the grown rectangles
      const double reach = 0.5 * std::hypot(a.fp.body.length_m + m2, a.fp.body.width_m + m2) +
                           0.5 * std::hypot(b.fp.body.length_m + m2, b.fp.body.width_m + m2);
      if (std::hypot(a.fp.x_m - b.fp.x_m, a.fp.y_m - b.fp.y_m) > reach) {
        continue;
      }
      if (!kinematics::footprints_overlap(a.fp, b.fp, margin_m_)) {
        continue;
      }
      const auto key = std::make_pair(a.state->vehicle_id, b.state->vehicle_id);
      now_overlapping.insert(key);
      if (overlapping_.count(key) == 0) {
        Collision c;
        c.t_s = t_s;
        c.a = key.first;
        c.b = key.second;
        c.ax_m = a.fp.x_m;
        c.ay_m = a.fp.y_m;
        c.bx_m = b.fp.x_m;
        c.by_m = b.fp.y_m;
        c.involves_agent = a.state->kind == wire::VehicleKind::KIND_AGENT ||
                           b.state->kind == wire::VehicleKind::KIND_AGENT;
        started.push_back(c);
        all_.push_back(c);
      }
    }
  }
  overlapping_ = std::move(now_overlapping);
  return started;
}

}  // namespace coopnav::observer
