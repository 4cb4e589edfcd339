# coopnav defaults: the single source of every default value. Types, ranges, units and
# meaning of each key: schema.yaml beside this file, rendered in docs/CONFIG.md.
# Override with --config FILE (same shape, any subset) and --set key=value.

map: "grid:4x4"

fleet:
  vehicles: 20
  dynamic_ratio: 0.25
  infrastructure: 1
  seed: 1
  time_scale: 1.0
  epoch_unix_s: 0.0
  timeout_s: 240.0
  state_rate_hz: 10.0
  start_spacing_s: 0.05
  departure_spacing_s: 0.5
  min_route_m: 150.0
  max_route_m: 0.0
  dynamic_speed_fraction: 0.7

dds:
  vendor: cyclonedds
  domain_id: 0
  fastdds_profiles: builtin
  cyclonedds_uri: builtin

faults:
  drop: 0.0
  delay_ms: [0.0, 0.0]
  duplicate: 0.0
  reorder: 0.0
  seed: 1
  topics: []

vehicle:
  id: 0
  v_max_mps: 10.0
  a_max_mps2: 2.0
  length_m: 4.0
  width_m: 1.8
  control_rate_hz: 20.0
  min_gap_m: 2.5
  headway_s: 0.8
  lateral_accel_mps2: 2.0
  entry_slack_s: 1.5
  max_trip_s: 600.0

infrastructure:
  id: 0
  heartbeat_hz: 2.0
  approach_distance_m: 45.0
  ack_timeout_s: 0.5
  gap_s: 0.5
  gamma1: 1.0
  gamma2: 1.0
  republish_s: 1.0

observer:
  collision_margin_m: 0.0
  trace: true
  settle_s: 1.0

log:
  level: info

run:
  out_dir: ""
