#ifndef COOPNAV__OBSERVER__COLLISION_MONITOR_HPP_
#define COOPNAV__OBSERVER__COLLISION_MONITOR_HPP_

#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/wire/messages.hpp"

namespace coopnav::observer
{

/// One collision: two footprints that started to overlap at t_s.
struct Collision
{
  double t_s{0.0};
  std::uint32_t a{0};
  std::uint32_t b{0};
  double ax_m{0.0}, ay_m{0.0}, bx_m{0.0}, by_m{0.0};
  bool involves_agent{false};
};

/// One collision of a vehicle with a static obstacle (the scenario's ground truth).
struct StaticCollision
{
  double t_s{0.0};
  std::uint32_t vehicle{0};
  std::uint32_t obstacle{0};  ///< index into the obstacles given to the monitor
  double x_m{0.0}, y_m{0.0};  ///< the vehicle's footprint centre then
  bool agent{false};
};

/// Ground-truth collision test over the broadcast states. Between vehicles: every vehicle on
/// the road is its footprint (centred on its state's x, y) moved on at its speed to the test
/// time (check()). With the static obstacles: each state as it comes in (update()), at its own
/// stamp and along the way swept from the car's previous state, nothing extrapolated. A pair
/// that starts to overlap is one collision, however long the overlap lasts.
class CollisionMonitor
{
public:
  explicit CollisionMonitor(double margin_m = 0.0, double max_age_s = 0.5)
  : margin_m_(margin_m), max_age_s_(max_age_s)
  {
  }

  /// The static obstacles (ground truth); every footprint is tested against them too.
  void set_obstacles(std::vector<kinematics::PlacedFootprint> obstacles)
  {
    obstacles_ = std::move(obstacles);
  }

  /// Keeps the newest state of each vehicle and tests it against the static obstacles.
  /// \return false for a sample older than the one kept (reordered or duplicated).
  bool update(const wire::VehicleState & state);
  /// Tests all pairs at time t_s; returns the collisions between vehicles that began now.
  std::vector<Collision> check(double t_s);

  const std::vector<Collision> & collisions() const { return all_; }
  const std::vector<StaticCollision> & static_collisions() const { return static_all_; }
  /// Static collisions that began since the last call.
  std::vector<StaticCollision> take_static_started();
  std::size_t on_road() const { return on_road_; }
  std::size_t max_on_road() const { return max_on_road_; }

private:
  void test_static(const wire::VehicleState * previous, const wire::VehicleState & state);

  double margin_m_;
  double max_age_s_;
  std::map<std::uint32_t, wire::VehicleState> latest_;
  std::set<std::pair<std::uint32_t, std::uint32_t>> overlapping_;
  std::vector<Collision> all_;
  std::vector<kinematics::PlacedFootprint> obstacles_;
  std::map<std::uint32_t, std::set<std::uint32_t>> touching_;  ///< vehicle -> obstacles
  std::vector<StaticCollision> static_all_;
  std::vector<StaticCollision> static_started_;
  std::size_t on_road_{0};
  std::size_t max_on_road_{0};
};

}  // namespace coopnav::observer

#endif  // COOPNAV__OBSERVER__COLLISION_MONITOR_HPP_
