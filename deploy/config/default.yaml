# coopnav defaults: the single source of every default value. Types, ranges, units and
# meaning of each key: schema.yaml beside this file, rendered in docs/CONFIG.md.
# Override with --config FILE (same shape, any subset) and --set key=value.

map: "grid:4x4"

fleet:
  vehicles: 20
  dynamic_ratio: 0.25
  infrastructure: 1
  standby_owners: 0
  seed: 1
  time_scale: 1.0
  epoch_unix_s: 0.0
  timeout_s: 240.0
  state_rate_hz: 10.0
  start_spacing_s: 0.05
  start_allowance_s: 0.0
  vehicle_niceness: 0
  departure_spacing_s: 0.5
  min_route_m: 150.0
  max_route_m: 0.0
  dynamic_speed_fraction: 0.7
  trips: []

dds:
  vendor: cyclonedds
  domain_id: 0
  fastdds_profiles: builtin
  cyclonedds_uri: builtin
  fastdds_discovery: multicast

# DDS Security (docs/ARCHITECTURE.md "Security"); used by deploy/fleet.
security:
  enabled: false
  dir: ""

faults:
  drop: 0.0
  delay_ms: [0.0, 0.0]
  duplicate: 0.0
  reorder: 0.0
  seed: 1
  topics: []

# Who hears whom (docs/ARCHITECTURE.md): the city is cut into square tiles, one DDS
# partition each; a vehicle publishes its state into its tile and reads the tiles near it.
locality:
  tile_m: 200.0
  hearing_m: 150.0
  lookahead_m: 60.0

vehicle:
  id: 0
  v_max_mps: 10.0
  a_max_mps2: 2.0
  length_m: 4.0
  width_m: 1.8
  wheelbase_m: 2.5
  rear_axle_offset_m: 0.8
  phi_max_rad: 0.55
  zeta_max_radps: 0.6
  control_rate_hz: 20.0
  replan_period_s: 0.2
  route_period_s: 2.0
  min_gap_m: 2.5
  headway_s: 0.8
  lateral_accel_mps2: 2.0
  entry_slack_s: 1.5
  max_trip_s: 600.0
  discovery_settle_s: 5.0
  discovery_quiet_s: 2.0
  discovery_max_s: 30.0

# Tiji / DL-Tiji / MDL goal selection (common/tiji/include/coopnav/tiji/params.hpp).
tiji:
  epsilon: 1.0
  i_max: 40
  lambda_x: 100.0
  lambda_y: 100.0
  lambda_theta: 2500.0
  lambda_phi: 400.0
  lambda_v: 100.0
  tau: 1.0
  backtracking_max: 8
  damping: 1.0e-6
  dt_s: 0.05
  t_g_min_s: 0.3
  t_g_max_s: 60.0
  split_max: 5
  split_depth_max: 1
  lane_margin_m: 0.05
  intermediate_speed_tolerance_mps: 1.0
  intermediate_phi_tolerance_rad: 0.2
  horizon_m: 25.0
  a_lat_max_mps2: 2.5
  a_plan_fraction: 0.8
  curvature_window_m: 6.0

infrastructure:
  id: 0
  heartbeat_hz: 2.0
  tick_phase: 0.5
  takeover_s: 1.0
  approach_distance_m: 45.0
  order_horizon_s: 6.0
  ack_timeout_s: 0.5
  gap_s: 0.5
  gamma1: 1.0
  gamma2: 1.0
  republish_s: 1.0

# Static obstacles and the sensor-driven layer (docs/ARCHITECTURE.md "Sensor-driven layer").
obstacles:
  count: 0
  length_m: 4.5
  width_m: 1.8
  lateral_offset_m: 1.2
  clear_of_crossroads_m: 25.0
  closures: 0
  closure_inset_m: 2.0

sensor:
  range_m: 30.0
  rays: 121
  fov_rad: 2.0944
  noise_sd_m: 0.02
  rate_hz: 5.0

occupancy:
  resolution_m: 0.2
  shadow_depth_m: 5.0
  clear_range_m: 30.0
  keep_radius_m: 60.0

escape:
  planner: rrt
  solve_time_s: 0.2
  goal_heading_tolerance_rad: 0.2
  goal_position_tolerance_m: 0.5
  goal_speed_tolerance_mps: 6.0
  goal_stretch_m: 10.0
  goal_clear_m: 3.0
  body_margin_m: 0.3
  abort_margin_m: 0.1
  dodge_range_m: 18.0
  standoff_m: 10.0
  left_m: 4.0
  right_m: 1.0
  retry_s: 0.5
  oncoming_clear_m: 60.0

observer:
  collision_margin_m: 0.0
  trace: true
  settle_s: 1.0

log:
  level: info

run:
  out_dir: ""
