#include <gtest/gtest.h>

#include <cmath>

#include "coopnav/escape/kinodynamic_planner.hpp"
#include "coopnav/kinematics/footprint.hpp"

namespace esc = coopnav::escape;
namespace kin = coopnav::kinematics;

namespace
{

// Straight two-lane road y in [-3.5, 3.5]; a box blocks the right lane for x in [20, 24].
struct Scene
{
  kin::Footprint footprint{kin::Footprint::from(kin::CarParams{})};
  double box_x0{20.0}, box_x1{24.0}, box_y0{-3.5}, box_y1{0.2};

  bool in_box(const coopnav::core::Vec2 & p) const
  {
    return p.x() >= box_x0 && p.x() <= box_x1 && p.y() >= box_y0 && p.y() <= box_y1;
  }

  bool valid(double x, double y, double th) const
  {
    const coopnav::core::Vec2 f{std::cos(th), std::sin(th)};
    const coopnav::core::Vec2 l{-f.y(), f.x()};
    // Dense sampling of the footprint (5 x 3 grid) against the box and the road edges, and the
    // box corners against the footprint.
    for (int i = 0; i < 5; ++i) {
      for (int j = 0; j < 3; ++j) {
        const double along = -footprint.rear_axle_offset_m + footprint.length_m * i / 4.0;
        const double across = footprint.width_m * (j / 2.0 - 0.5);
        const coopnav::core::Vec2 p = coopnav::core::Vec2{x, y} + along * f + across * l;
        if (in_box(p) || std::abs(p.y()) > 3.5) {
          return false;
        }
      }
    }
    for (const auto & c : {coopnav::core::Vec2{box_x0, box_y1}, coopnav::core::Vec2{box_x1, box_y1}}) {
      if (footprint.contains(x, y, th, c)) {
        return false;
      }
    }
    return true;
  }
};

// An escape on the scene's road from `start` to `goal` within x in [0, x_max_m].
esc::EscapeProblem road_problem(const Scene & scene, const kin::State & start,
                                const kin::State & goal, double x_max_m)
{
  esc::EscapeProblem pb;
  pb.start = start;
  pb.goal = goal;
  pb.x_min_m = 0.0;
  pb.x_max_m = x_max_m;
  pb.y_min_m = -3.5;
  pb.y_max_m = 3.5;
  pb.is_valid = [&scene](double x, double y, double th) { return scene.valid(x, y, th); };
  return pb;
}

}  // namespace

TEST(KinodynamicPlanner, AvoidsABoxOnAStraightLaneWithinBounds)
{
  esc::KinodynamicPlanner::set_seed(42);
  const kin::CarParams car;
  esc::EscapeParams params;
  params.solve_time_s = 2.0;
  const esc::KinodynamicPlanner planner(car, params);
  const Scene scene;
  const esc::EscapeProblem pb =
    road_problem(scene, {5.0, -1.75, 0.0, 0.0, 4.0}, {40.0, -1.75, 0.0, 0.0, 4.0}, 50.0);
  const esc::EscapeResult r = planner.solve(pb);
  ASSERT_TRUE(r.success);
  ASSERT_GE(r.trajectory.size(), 2u);
  EXPECT_LE(r.goal_distance, 1.0);
  const kin::State & end = r.trajectory.back().state;
  EXPECT_NEAR(end.x_m, 40.0, params.goal_position_tolerance_m + 1e-9);
  for (const auto & s : r.trajectory) {
    ASSERT_TRUE(kin::within_bounds(s.state, s.control, car, 1e-9)) << "t=" << s.t_s;
    ASSERT_TRUE(scene.valid(s.state.x_m, s.state.y_m, s.state.theta_rad)) << "t=" << s.t_s;
  }
  // It must have gone round the box: somewhere beside it, the car is in the left lane.
  bool passed_left = false;
  for (const auto & s : r.trajectory) {
    passed_left = passed_left || (s.state.x_m > 19.0 && s.state.x_m < 25.0 && s.state.y_m > 0.5);
  }
  EXPECT_TRUE(passed_left);
  // The recorded controls reproduce the path.
  const kin::State re = kin::resimulate(r.trajectory, params.integration_substeps, car);
  EXPECT_NEAR(re.x_m, end.x_m, 1e-9);
}

TEST(KinodynamicPlanner, ReportsFailureWhenBlocked)
{
  esc::EscapeParams params;
  params.solve_time_s = 0.05;
  const esc::KinodynamicPlanner planner({}, params);
  esc::EscapeProblem pb;
  pb.start = {5.0, 0.0, 0.0, 0.0, 2.0};
  pb.goal = {40.0, 0.0, 0.0, 0.0, 2.0};
  pb.x_min_m = 0.0;
  pb.x_max_m = 50.0;
  pb.y_min_m = -3.5;
  pb.y_max_m = 3.5;
  pb.is_valid = [](double x, double, double) { return x < 20.0; };  // a wall across the road
  const esc::EscapeResult r = planner.solve(pb);
  EXPECT_FALSE(r.success);
}

// The hand-back state leaves the MDL a car it can keep in the lane: at the escape's end the
// heading is within tolerance now and also once the steering is centred at full rate. The
// fleet's goal (0.2 rad, 7.5 m/s +- 6) over 20 seeds; without the second condition some escapes
// ended with the steering far over (in a fleet: 0.4 rad more turn, into the opposite lane).
TEST(KinodynamicPlanner, EndsWithAHeadingThatHoldsOnceTheSteeringIsCentred)
{
  const kin::CarParams car;
  esc::EscapeParams params;
  params.solve_time_s = 1.0;
  params.goal_heading_tolerance_rad = 0.2;
  params.goal_speed_tolerance_mps = 6.0;
  const esc::KinodynamicPlanner planner(car, params);
  const Scene scene;
  int solved = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    esc::KinodynamicPlanner::set_seed(seed);
    esc::EscapeProblem pb =
      road_problem(scene, {5.0, -1.75, 0.0, 0.0, 7.5}, {34.0, -1.75, 0.0, 0.0, 7.5}, 60.0);
    pb.goal_along_m = 10.0;
    const esc::EscapeResult r = planner.solve(pb);
    if (!r.success) {
      continue;
    }
    ++solved;
    const kin::State & end = r.trajectory.back().state;
    const double settled = end.theta_rad + kin::heading_change_to_centre_steering_rad(end, car);
    EXPECT_LE(std::abs(end.theta_rad), 0.2 + 1e-9) << "seed " << seed;
    EXPECT_LE(std::abs(settled), 0.2 + 1e-9) << "seed " << seed << ": steering " << end.phi_rad
                                             << " rad at " << end.v_mps << " m/s";
  }
  EXPECT_GE(solved, 15);
}
