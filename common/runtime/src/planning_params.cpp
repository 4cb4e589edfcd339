#include "coopnav/runtime/planning_params.hpp"

namespace coopnav::runtime
{

kinematics::CarParams car_params(const config::Config & cfg)
{
  kinematics::CarParams c;
  c.wheelbase_m = cfg.get_double("vehicle.wheelbase_m");
  c.v_max_mps = cfg.get_double("vehicle.v_max_mps");
  c.a_max_mps2 = cfg.get_double("vehicle.a_max_mps2");
  c.phi_max_rad = cfg.get_double("vehicle.phi_max_rad");
  c.zeta_max_radps = cfg.get_double("vehicle.zeta_max_radps");
  c.length_m = cfg.get_double("vehicle.length_m");
  c.width_m = cfg.get_double("vehicle.width_m");
  c.rear_axle_offset_m = cfg.get_double("vehicle.rear_axle_offset_m");
  if (c.rear_axle_offset_m + c.wheelbase_m > c.length_m) {
    throw config::ConfigError("vehicle.wheelbase_m: rear_axle_offset_m + wheelbase_m (" +
                              std::to_string(c.rear_axle_offset_m + c.wheelbase_m) +
                              ") exceeds length_m (" + std::to_string(c.length_m) + ")");
  }
  return c;
}

tiji::Params tiji_params(const config::Config & cfg)
{
  tiji::Params p;
  p.epsilon = cfg.get_double("tiji.epsilon");
  p.i_max = static_cast<int>(cfg.get_int("tiji.i_max"));
  p.lambda_x = cfg.get_double("tiji.lambda_x");
  p.lambda_y = cfg.get_double("tiji.lambda_y");
  p.lambda_theta = cfg.get_double("tiji.lambda_theta");
  p.lambda_phi = cfg.get_double("tiji.lambda_phi");
  p.lambda_v = cfg.get_double("tiji.lambda_v");
  p.tau = cfg.get_double("tiji.tau");
  p.backtracking_max = static_cast<int>(cfg.get_int("tiji.backtracking_max"));
  p.damping = cfg.get_double("tiji.damping");
  p.dt_s = cfg.get_double("tiji.dt_s");
  p.t_g_min_s = cfg.get_double("tiji.t_g_min_s");
  p.t_g_max_s = cfg.get_double("tiji.t_g_max_s");
  p.split_max = static_cast<int>(cfg.get_int("tiji.split_max"));
  p.split_depth_max = static_cast<int>(cfg.get_int("tiji.split_depth_max"));
  p.lane_margin_m = cfg.get_double("tiji.lane_margin_m");
  p.intermediate_speed_tolerance_mps = cfg.get_double("tiji.intermediate_speed_tolerance_mps");
  p.intermediate_phi_tolerance_rad = cfg.get_double("tiji.intermediate_phi_tolerance_rad");
  p.horizon_m = cfg.get_double("tiji.horizon_m");
  p.a_lat_max_mps2 = cfg.get_double("tiji.a_lat_max_mps2");
  p.a_plan_fraction = cfg.get_double("tiji.a_plan_fraction");
  p.curvature_window_m = cfg.get_double("tiji.curvature_window_m");
  if (p.t_g_min_s >= p.t_g_max_s) {
    throw config::ConfigError("tiji.t_g_min_s: must be below tiji.t_g_max_s");
  }
  return p;
}

}  // namespace coopnav::runtime
