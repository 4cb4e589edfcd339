#include "coopnav/observer/collision_monitor.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/kinematics/footprint.hpp"

namespace coopnav::observer
{

bool CollisionMonitor::update(const wire::VehicleState & state)
{
  auto it = latest_.find(state.vehicle_id);
  if (it != latest_.end() && state.seq <= it->second.seq) {
    return false;
  }
  latest_[state.vehicle_id] = state;
  return true;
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
    // States give the footprint centre: a rear-axle offset of half the length centres it.
    kinematics::Footprint f{st.length_m, st.width_m, 0.5 * st.length_m};
    bodies.push_back({&st,
                      {f, st.x_m + st.v_mps * dt * std::cos(st.theta_rad),
                       st.y_m + st.v_mps * dt * std::sin(st.theta_rad), st.theta_rad}});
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
  static_started_.clear();
  std::set<std::pair<std::uint32_t, std::uint32_t>> now_touching;
  for (const auto & a : bodies) {
    for (std::size_t k = 0; k < obstacles_.size(); ++k) {
      const auto & o = obstacles_[k];
      const core::Vec2 oc = o.body.centre(o.x_m, o.y_m, o.theta_rad);
      const double m2 = 2.0 * margin_m_;  // bounding circles of the grown rectangles
      const double reach = 0.5 * std::hypot(a.fp.body.length_m + m2, a.fp.body.width_m + m2) +
                           0.5 * std::hypot(o.body.length_m + m2, o.body.width_m + m2);
      if (std::hypot(a.fp.x_m - oc.x(), a.fp.y_m - oc.y()) > reach ||
          !kinematics::footprints_overlap(a.fp, o, margin_m_)) {
        continue;
      }
      const auto key = std::make_pair(a.state->vehicle_id, static_cast<std::uint32_t>(k));
      now_touching.insert(key);
      if (touching_.count(key) == 0) {
        StaticCollision c{t_s, key.first, key.second, a.fp.x_m, a.fp.y_m,
                          a.state->kind == wire::VehicleKind::KIND_AGENT};
        static_started_.push_back(c);
        static_all_.push_back(c);
      }
    }
  }
  touching_ = std::move(now_touching);
  return started;
}

}  // namespace coopnav::observer
