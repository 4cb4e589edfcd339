// The planners' parameters from YAML: the shipped defaults are the structs' defaults (one
// set of numbers, checked here rather than trusted), overrides reach the fields, and
// inconsistent values are refused with the key named.
#include <gtest/gtest.h>

#include "coopnav/runtime/planning_params.hpp"

namespace rt = coopnav::runtime;
using coopnav::config::Config;
using coopnav::config::ConfigError;

TEST(PlanningParams, ShippedDefaultsAreTheLibraryDefaults)
{
  const Config cfg = Config::load();
  const coopnav::kinematics::CarParams c = rt::car_params(cfg);
  const coopnav::kinematics::CarParams d;
  EXPECT_DOUBLE_EQ(c.wheelbase_m, d.wheelbase_m);
  EXPECT_DOUBLE_EQ(c.v_max_mps, d.v_max_mps);
  EXPECT_DOUBLE_EQ(c.a_max_mps2, d.a_max_mps2);
  EXPECT_DOUBLE_EQ(c.phi_max_rad, d.phi_max_rad);
  EXPECT_DOUBLE_EQ(c.zeta_max_radps, d.zeta_max_radps);
  EXPECT_DOUBLE_EQ(c.length_m, d.length_m);
  EXPECT_DOUBLE_EQ(c.width_m, d.width_m);
  EXPECT_DOUBLE_EQ(c.rear_axle_offset_m, d.rear_axle_offset_m);

  const coopnav::tiji::Params p = rt::tiji_params(cfg);
  const coopnav::tiji::Params q;
  EXPECT_DOUBLE_EQ(p.epsilon, q.epsilon);
  EXPECT_EQ(p.i_max, q.i_max);
  EXPECT_DOUBLE_EQ(p.lambda_x, q.lambda_x);
  EXPECT_DOUBLE_EQ(p.lambda_y, q.lambda_y);
  EXPECT_DOUBLE_EQ(p.lambda_theta, q.lambda_theta);
  EXPECT_DOUBLE_EQ(p.lambda_phi, q.lambda_phi);
  EXPECT_DOUBLE_EQ(p.lambda_v, q.lambda_v);
  EXPECT_DOUBLE_EQ(p.tau, q.tau);
  EXPECT_EQ(p.backtracking_max, q.backtracking_max);
  EXPECT_DOUBLE_EQ(p.damping, q.damping);
  EXPECT_DOUBLE_EQ(p.dt_s, q.dt_s);
  EXPECT_DOUBLE_EQ(p.t_g_min_s, q.t_g_min_s);
  EXPECT_DOUBLE_EQ(p.t_g_max_s, q.t_g_max_s);
  EXPECT_EQ(p.split_max, q.split_max);
  EXPECT_EQ(p.split_depth_max, q.split_depth_max);
  EXPECT_DOUBLE_EQ(p.lane_margin_m, q.lane_margin_m);
  EXPECT_DOUBLE_EQ(p.intermediate_speed_tolerance_mps, q.intermediate_speed_tolerance_mps);
  EXPECT_DOUBLE_EQ(p.intermediate_phi_tolerance_rad, q.intermediate_phi_tolerance_rad);
  EXPECT_DOUBLE_EQ(p.horizon_m, q.horizon_m);
  EXPECT_DOUBLE_EQ(p.a_lat_max_mps2, q.a_lat_max_mps2);
  EXPECT_DOUBLE_EQ(p.a_plan_fraction, q.a_plan_fraction);
  EXPECT_DOUBLE_EQ(p.curvature_window_m, q.curvature_window_m);
}

TEST(PlanningParams, OverridesReachTheFields)
{
  const Config cfg = Config::load({}, {"tiji.horizon_m=40", "vehicle.phi_max_rad=0.4", "tiji.i_max=12"});
  EXPECT_DOUBLE_EQ(rt::tiji_params(cfg).horizon_m, 40.0);
  EXPECT_EQ(rt::tiji_params(cfg).i_max, 12);
  EXPECT_DOUBLE_EQ(rt::car_params(cfg).phi_max_rad, 0.4);
}

TEST(PlanningParams, InconsistentValuesAreRefusedNamingTheKey)
{
  try {
    rt::car_params(Config::load({}, {"vehicle.wheelbase_m=3.5"}));
    FAIL() << "a wheelbase longer than the body was accepted";
  } catch (const ConfigError & e) {
    EXPECT_NE(std::string(e.what()).find("vehicle.wheelbase_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(rt::tiji_params(Config::load({}, {"tiji.t_g_min_s=5", "tiji.t_g_max_s=4"})), ConfigError);
  EXPECT_THROW(Config::load({}, {"tiji.split_max=0"}), ConfigError);
}
