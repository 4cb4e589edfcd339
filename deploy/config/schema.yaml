# The schema of every configuration key: type, range, unit, meaning. Defaults live only in
# default.yaml. docs/CONFIG.md is generated from both (coopnav-config --markdown) and a test
# keeps it in step. Types: int, double, bool, string, enum (values), doubles (list, length),
# strings (list). A key not listed here is an error wherever it appears.

map:
  type: string
  description: >-
    City the fleet drives in: "grid:RxC" (built-in generated city of R x C crossroads, runs
    anywhere) or the path of an OpenStreetMap extract (.osm, .osm.gz, .osm.pbf).

fleet.vehicles: {type: int, min: 1, max: 1000, description: "Vehicles started (agents plus dynamic obstacles), one OS process each."}
fleet.dynamic_ratio: {type: double, min: 0.0, max: 1.0, description: "Share of the vehicles that are uncontrolled dynamic obstacles (rounded to the nearest count, halves up)."}
fleet.infrastructure: {type: int, min: 1, max: 64, description: "Infrastructure processes; the crossroads are partitioned among them."}
fleet.standby_owners: {type: int, min: 0, max: 8, description: "Standby infrastructure processes (ids fleet.infrastructure and up). A standby owns nothing at first; it hears the tiles of every crossroad and takes over each crossroad whose owner's lease has lapsed for infrastructure.takeover_s (a crashed or cut-off owner)."}
fleet.seed: {type: int, min: 0, max: 4294967295, description: "Seed of every random choice of a run (start/goal pairs, fault injection streams)."}
fleet.time_scale: {type: double, min: 0.01, max: 100.0, unit: "sim s / wall s", description: "Simulation speed: sim_time = (wall - epoch) * time_scale. Below 1 runs a large fleet slower than real time."}
fleet.epoch_unix_s: {type: double, min: 0.0, unit: s, description: "Wall instant (Unix time) at which sim time is 0; 0 = now. Set by deploy/fleet so that all processes share one clock."}
fleet.timeout_s: {type: double, min: 1.0, max: 86400.0, unit: "wall s", description: "deploy/fleet stops the run this long after sim time 0 even if vehicles are still driving (then the run fails)."}
fleet.start_allowance_s: {type: double, min: 0.0, max: 3600.0, unit: "wall s", description: "Wall time deploy/fleet leaves from the first process's start to sim time 0, for every process to start and discover the others before any car moves. 0 = sized from the fleet: 2 + fleet.start_spacing_s per process + 0.02 N + N^2 / 120 (N^2 / 100 in a fleet of both vendors) (+ 2 with security.enabled): 2.8 s for 6 vehicles, 18.2 s for 40, 92 s for 100, 540 s for 250 (one owner, either vendor); 109 s for 100 mixed. Discovery is all-to-all, so it grows with N^2; at N = 100 on 2 cores a start at 9 s left 54-89 % of the first minutes' orders unanswered, one at 60 s 2.5 % and missed 1.4 % of the control ticks, one at 90 s 0.04 % (Fast DDS); Cyclone DDS, which needed N^2 / 100 until its heartbeats every 500 ms (session 35), ran ok at N = 100 with 92.5 s; the mixed fleet, marginal at N = 100, keeps N^2 / 100 (session 36) (docs/PERFORMANCE.md, \"Sim time 0 after discovery\")."}
fleet.state_rate_hz: {type: double, min: 1.0, max: 100.0, unit: "Hz (sim)", description: "Rate at which each vehicle publishes its VehicleState."}
fleet.start_spacing_s: {type: double, min: 0.0, max: 10.0, unit: "wall s", description: "Pause between process starts, so that discovery is not hit by all participants at once."}
fleet.vehicle_niceness: {type: int, min: 0, max: 19, description: "deploy/fleet starts every vehicle process with this nice value, the owners and the observer at 0. Every process is a session of its own, so where the kernel groups tasks by session (kernel.sched_autogroup_enabled=1) the vehicle's autogroup gets this nice value too: otherwise CFS shares the CPU between sessions first and the task's nice does nothing. 0 (the default) = every process an equal share. At N = 100 on 2 cores, 10 starved the owners less (14-28 % of orders unanswered instead of 60-80 %) but stalled the vehicles more (real-time factor 0.79-0.81 instead of 0.90-0.96), with collisions and rejoin storms in some runs; docs/PERFORMANCE.md, \"Who gets the cores\"."}
fleet.departure_spacing_s: {type: double, min: 0.0, max: 60.0, unit: "s (sim)", description: "Vehicle i departs at sim time i * spacing (after the fleet's start-up allowance)."}
fleet.min_route_m: {type: double, min: 0.0, max: 100000.0, unit: m, description: "Trips shorter than this are redrawn (while another start/goal pair can be found)."}
fleet.max_route_m: {type: double, min: 0.0, max: 1000000.0, unit: m, description: "Trips longer than this are redrawn (0 = no bound); keeps runs on a large map short."}
fleet.dynamic_speed_fraction: {type: double, min: 0.1, max: 1.0, description: "Each dynamic obstacle's top speed is drawn uniformly in [fraction, 1] * vehicle.v_max_mps."}
fleet.trips:
  type: strings
  description: >-
    Pinned trips: entry i is vehicle i's route as TG node ids joined by '-' ("3-4-5": the lane
    from node 3 to 4, then on to 5; at least 3 nodes, each pair joined by a lane, first lane
    listed if several), driven from the start of its first lane to the end of its last one.
    Kind, departure and speed are drawn as usual; vehicles without an entry keep the trips
    drawn without pins. [] = every trip drawn. Node ids: on grid:RxC node r*C+c is at
    (c, r) * block_m; on any map `coopnav-map route MAP --from A --to B` prints them.

dds.vendor: {type: enum, values: [fastdds, cyclonedds, mixed], description: "DDS implementation. mixed: processes alternate vendors on one domain (even vehicle id and infrastructure id -> fastdds, odd -> cyclonedds, observer -> cyclonedds). Environment COOPNAV_DDS_VENDOR overrides it."}
dds.domain_id: {type: int, min: 0, max: 232, description: "DDS domain of the run. Parallel runs on one host need domains at least 4 apart when a process uses the builtin vendor configuration: discovery on loopback probes 400 participant indices, 2 ports each, and domains are only 250 ports apart, so a Fast DDS participant reaches the next three domains (measured: samples from domain 150 arrived in 151, 152 and 153, not 154). Fleets of deploy/fleet size the range to the fleet, which keeps neighbouring domains apart up to 110 processes."}
dds.fastdds_profiles: {type: string, description: "Fast DDS XML profiles file with participant profile \"coopnav_participant\"; builtin = deploy/dds/fastdds.xml as built into the binary (loopback only); \"\" = Fast DDS defaults (all interfaces). deploy/fleet passes a copy of deploy/dds/fastdds.xml whose participant range is sized to the fleet (processes + 8)."}
dds.cyclonedds_uri: {type: string, description: "Cyclone DDS configuration as CYCLONEDDS_URI takes it (file://... or inline XML); builtin = deploy/dds/cyclonedds.xml as built into the binary (loopback only); \"\" = Cyclone defaults. deploy/fleet passes file:// a copy of deploy/dds/cyclonedds.xml whose participant index range is sized to the fleet (processes + 8)."}
dds.fastdds_discovery: {type: enum, values: [multicast, server], description: "How deploy/fleet's Fast DDS participants discover each other. multicast: simple discovery (SPDP multicast, and unicast initial peers where Cyclone takes part). server: deploy/fleet starts coopnav-discovery-server (127.0.0.1, port 7100 + dds.domain_id) and makes every other participant its client, so that each exchanges its participant and endpoint announcements with the server only instead of with every participant; it needs every process on Fast DDS, dds.fastdds_profiles=builtin, no security.enabled and no network namespaces. Experimental: at N = 100 it removed the start-up burst (18-28 times fewer receive-buffer drops), but with Fast DDS 2.9.1 it left readers matched to writers whose data never came in 3 of 4 runs (docs/PERFORMANCE.md, \"Fast DDS discovery through a server\"). A process started on its own (not by deploy/fleet) always uses simple discovery."}

security.enabled: {type: bool, description: "DDS Security (authentication, access control, encryption; docs/ARCHITECTURE.md \"Security\"). Read by deploy/fleet: it makes (or takes from security.dir) a CA, one identity per process and the governance and permissions documents, and gives each process its identity through its own vendor configuration file (dds.fastdds_profiles / dds.cyclonedds_uri). Needs one vendor (dds.vendor=mixed is refused: cross-vendor secure sessions are broken upstream, cyclonedds#1547), the builtin vendor configuration, and dds.domain_id <= 230. A process started by hand is secured only by the vendor configuration it is given."}
security.dir: {type: string, description: "Folder of security files as deploy/security/make-pki writes them (ca.pem, governance.p7s, <identity>.pem/.key/.permissions.p7s for vehicle-i, infrastructure-j, observer); deploy/fleet checks every file with openssl before it starts anything. \"\" = deploy/fleet makes a fresh PKI for the run in OUT/security."}

faults.drop: {type: double, min: 0.0, max: 1.0, description: "Probability that a received sample is discarded (per reader, seeded)."}
faults.delay_ms: {type: doubles, length: 2, min: 0.0, max: 60000.0, unit: "wall ms", description: "[min, max]: each received sample is delivered late by a uniform draw in this window; [0, 0] = on time."}
faults.duplicate: {type: double, min: 0.0, max: 1.0, description: "Probability that a received sample is delivered twice."}
faults.reorder: {type: double, min: 0.0, max: 1.0, description: "Probability that a received sample is held back behind the next one."}
faults.seed: {type: int, min: 0, max: 4294967295, description: "Seed of the fault streams (mixed with the process identity)."}
faults.topics: {type: strings, values: [vehicle_state, route, order, ack, slots, release, platoon, ownership], description: "Topics the faults apply to; [] = every topic."}

locality.tile_m: {type: double, min: 0.0, max: 100000.0, unit: m, description: "Side of the square tiles the city is cut into, one DDS partition per tile (tile_I_J): a vehicle publishes its state into its tile and reads the tiles near it, owners read the tiles near their crossroads, the observer reads every tile (partition tile_*). 0 = no partitions, every process hears every other (the topology that collapses near 75 processes on 2 cores, DDS-NOTES)."}
locality.hearing_m: {type: double, min: 10.0, max: 100000.0, unit: m, description: "A vehicle hears the state, route and platoon messages of every vehicle within this distance; an owner hears this far around its crossroads. At least the car-following range (85 m) and infrastructure.approach_distance_m."}
locality.lookahead_m: {type: double, min: 0.0, max: 10000.0, unit: m, description: "A vehicle makes the state writer of a tile this far ahead on its itinerary before it enters it, so the readers there have matched it by then."}

vehicle.id: {type: int, min: 0, max: 65535, description: "This vehicle's id (unique in the fleet). Set per process by deploy/fleet."}
vehicle.v_max_mps: {type: double, min: 0.5, max: 40.0, unit: m/s, description: "Top speed."}
vehicle.a_max_mps2: {type: double, min: 0.1, max: 10.0, unit: m/s^2, description: "Largest acceleration and braking."}
vehicle.length_m: {type: double, min: 1.0, max: 20.0, unit: m, description: "Footprint length (collision checks, conflict regions)."}
vehicle.width_m: {type: double, min: 0.5, max: 4.0, unit: m, description: "Footprint width."}
vehicle.wheelbase_m: {type: double, min: 0.5, max: 10.0, unit: m, description: "L of the car model (eq 5.14): rear axle to front axle."}
vehicle.rear_axle_offset_m: {type: double, min: 0.0, max: 10.0, unit: m, description: "Rear bumper to rear axle; the model's reference point is the middle of the rear axle."}
vehicle.phi_max_rad: {type: double, min: 0.05, max: 1.2, unit: rad, description: "Largest steering angle |phi| (eq 5.15); with the wheelbase it sets the smallest turning radius L / tan(phi_max)."}
vehicle.zeta_max_radps: {type: double, min: 0.01, max: 5.0, unit: rad/s, description: "Largest steering rate |zeta| (eq 5.15)."}
vehicle.control_rate_hz: {type: double, min: 1.0, max: 200.0, unit: "Hz (sim)", description: "Rate of the onboard control loop that integrates the car."}
vehicle.replan_period_s: {type: double, min: 0.02, max: 5.0, unit: "s (sim)", description: "Period of the onboard local planning: every period a new Tiji / DL-Tiji plan from the car's actual state (MDL free driving, or CDL fixed t_g while early for a crossing slot). Between plans the car follows the last one's steering, its acceleration capped by the speed laws."}
vehicle.route_period_s: {type: double, min: 0.1, max: 600.0, unit: "s (sim)", description: "The vehicle announces its route again this often: a route announcement lost on the way (a reader's fault injection, a late joiner) is repaired, so that an owner always learns of a car that approaches one of its crossroads."}
vehicle.min_gap_m: {type: double, min: 0.5, max: 50.0, unit: m, description: "Bumper-to-bumper distance kept to the vehicle ahead when stopped."}
vehicle.headway_s: {type: double, min: 0.0, max: 10.0, unit: s, description: "Extra gap per unit of own speed kept to the vehicle ahead (time headway)."}
vehicle.lateral_accel_mps2: {type: double, min: 0.5, max: 10.0, unit: m/s^2, description: "Speed in turns is limited so that v^2 * curvature stays below this."}
vehicle.entry_slack_s: {type: double, min: 0.1, max: 30.0, unit: "s (sim)", description: "A crossing slot not started this long after its entry time is given back (Release) and asked for again."}
vehicle.max_trip_s: {type: double, min: 10.0, max: 86400.0, unit: "s (sim)", description: "A vehicle that has not arrived this long after its departure gives up (exit code 1)."}
vehicle.discovery_settle_s: {type: double, min: 0.0, max: 120.0, unit: "s (wall)", description: "A vehicle whose process made its DDS readers and writers only after sim time 0 (the start-up allowance deploy/fleet gives every process to start and discover the others) departs no sooner than this after making them, and then only once discovery has settled (vehicle.discovery_quiet_s). A process up before sim time 0 is not held."}
vehicle.discovery_quiet_s: {type: double, min: 0.0, max: 60.0, unit: "s (wall)", description: "A late-started vehicle (vehicle.discovery_settle_s) departs once no new DDS endpoint matched its state reader or its state writer for this long: discovery on a loaded host comes in bursts, and a fixed wait let a car depart 1.8 m in front of a car it first heard 2 s later."}
vehicle.discovery_max_s: {type: double, min: 0.0, max: 600.0, unit: "s (wall)", description: "A late-started vehicle whose discovery is still matching this long after it made its endpoints departs anyway, with a warning (not below vehicle.discovery_settle_s)."}

tiji.epsilon: {type: double, min: 0.001, max: 100.0, description: "Tiji succeeds when J <= epsilon (eq 5.11, not squared). With the default weights, J <= 1 means |dx|, |dy| <= 0.1 m, |dtheta| <= 0.02 rad, |dphi| <= 0.05 rad, |dv| <= 0.1 m/s."}
tiji.i_max: {type: int, min: 1, max: 1000, description: "Most correction iterations of one Tiji run (Alg. 1)."}
tiji.lambda_x: {type: double, min: 0.0, max: 1.0e6, unit: 1/m^2, description: "Weight of dx^2 in J."}
tiji.lambda_y: {type: double, min: 0.0, max: 1.0e6, unit: 1/m^2, description: "Weight of dy^2 in J."}
tiji.lambda_theta: {type: double, min: 0.0, max: 1.0e6, unit: 1/rad^2, description: "Weight of dtheta^2 in J."}
tiji.lambda_phi: {type: double, min: 0.0, max: 1.0e6, unit: 1/rad^2, description: "Weight of dphi^2 in J."}
tiji.lambda_v: {type: double, min: 0.0, max: 1.0e6, unit: s^2/m^2, description: "Weight of dv^2 in J."}
tiji.tau: {type: double, min: 0.01, max: 1.0, description: "Initial correction coefficient (eq 5.13), halved on backtracking."}
tiji.backtracking_max: {type: int, min: 0, max: 30, description: "Halvings of tau tried before an iteration gives up."}
tiji.damping: {type: double, min: 0.0, max: 1.0, description: "Levenberg-Marquardt term of the damped pseudo-inverse of the sensitivity."}
tiji.dt_s: {type: double, min: 0.001, max: 0.5, unit: s, description: "Integration step of a plan; the control is held per step."}
tiji.t_g_min_s: {type: double, min: 0.01, max: 10.0, unit: s, description: "Lower bound on t_g when it is optimised (free driving)."}
tiji.t_g_max_s: {type: double, min: 1.0, max: 600.0, unit: s, description: "Upper bound on t_g when it is optimised."}
tiji.split_max: {type: int, min: 1, max: 20, description: "Largest n of DL-Tiji's n-split (Alg. 4)."}
tiji.split_depth_max: {type: int, min: 0, max: 5, description: "How often a split piece that leaves the road is split again (Alg. 3)."}
tiji.lane_margin_m: {type: double, min: 0.0, max: 2.0, unit: m, description: "Clearance DL-Tiji keeps between the footprint and the lane edge; covers the motion between the checked samples."}
tiji.intermediate_speed_tolerance_mps: {type: double, min: 0.0, max: 10.0, unit: m/s, description: "|dv| tolerated at DL-Tiji's split states."}
tiji.intermediate_phi_tolerance_rad: {type: double, min: 0.0, max: 1.0, unit: rad, description: "|dphi| tolerated at DL-Tiji's split states."}
tiji.horizon_m: {type: double, min: 1.0, max: 500.0, unit: m, description: "MDL goal distance delta ahead along the itinerary."}
tiji.a_lat_max_mps2: {type: double, min: 0.1, max: 10.0, unit: m/s^2, description: "The MDL goal speed is capped by sqrt(a_lat_max / |curvature|)."}
tiji.a_plan_fraction: {type: double, min: 0.05, max: 1.0, description: "The MDL goal speed is capped by what this fraction of a_max reaches over the horizon."}
tiji.curvature_window_m: {type: double, min: 0.0, max: 100.0, unit: m, description: "Arc length around the goal over which its curvature is taken (largest)."}

infrastructure.id: {type: int, min: 0, max: 71, description: "This infrastructure process's index in [0, fleet.infrastructure + fleet.standby_owners): below fleet.infrastructure an owner of the crossroads with id % fleet.infrastructure == index, from there a standby. Set per process by deploy/fleet."}
infrastructure.takeover_s: {type: double, min: 0.0, max: 60.0, unit: "s (sim)", description: "A standby takes over a crossroad that has had no owner (no heartbeat naming it within its lease) for this long; standby j waits (1 + j) times this, so that two standbys do not both take it. A standby takes nothing in its first two leases (it has not heard every owner yet)."}
infrastructure.heartbeat_hz: {type: double, min: 0.5, max: 50.0, unit: "Hz (wall)", description: "Rate of the CrossroadOwnership heartbeat."}
infrastructure.tick_phase: {type: double, min: 0.0, max: 0.95, unit: "control periods", description: "An owner's loop ticks at the vehicles' control rate, this fraction of a period after the vehicles' ticks, which all fall at once: so that it does not wait for the CPU behind every vehicle of the fleet. 0 ticks with them."}
infrastructure.approach_distance_m: {type: double, min: 5.0, max: 1000.0, unit: m, description: "The owner watches vehicles this far before each owned crossroad's entry; an agent there is sent a coordination order once it is within infrastructure.order_horizon_s of the entry (must exceed the braking distance at top speed)."}
infrastructure.order_horizon_s: {type: double, min: 0.5, max: 120.0, unit: "s (sim)", description: "An agent is ordered once it could reach the entry within this time at full acceleration: at top speed well before its non-return point (x1 - v^2 / 2 a_max), so the ACK round and the decision are done before it must brake for want of a slot."}
infrastructure.ack_timeout_s: {type: double, min: 0.05, max: 30.0, unit: "s (sim)", description: "Time an owner waits for ACKs to an order; an agent that has not answered by then gets no slot in this round (it is asked again)."}
infrastructure.gap_s: {type: double, min: 0.0, max: 10.0, unit: "s (sim)", description: "Clearance between two consecutive slots at one crossroad."}
infrastructure.gamma1: {type: double, min: 0.0, max: 1000.0, description: "Weight of max T (the latest arrival at the goal) in the crossing-order cost (eq 5.35)."}
infrastructure.gamma2: {type: double, min: 0.0, max: 1000.0, unit: s, description: "Weight of |chi| (the number of vehicles slowed down) in the crossing-order cost (eq 5.35)."}
infrastructure.republish_s: {type: double, min: 0.1, max: 60.0, unit: "s (sim)", description: "Slot assignments are sent again this often while they hold slots, so that a lost one is repaired."}

obstacles.count: {type: int, min: 0, max: 1000, description: "Static obstacles (parked cars, boxes) placed on lanes of two-way streets, at most one per street, seeded by fleet.seed. Every process derives the same list; the observer checks collisions against it and the vehicles' range sensors see it. 0 = none; with obstacles.closures 0 too, the vehicles' sensor-driven layer is off."}
obstacles.length_m: {type: double, min: 0.5, max: 30.0, unit: m, description: "Length of each static obstacle (along its lane)."}
obstacles.width_m: {type: double, min: 0.2, max: 10.0, unit: m, description: "Width of each static obstacle (across its lane)."}
obstacles.lateral_offset_m: {type: double, min: -5.0, max: 5.0, unit: m, description: "An obstacle's centre lies this far right of its lane's centre line (1.2 m with a 1.8 m width: a parked car from 0.3 m to 2.1 m right of the lane centre, sticking out of a 3.5 m lane's kerb by 0.35 m; a 1.8 m car cannot pass inside its lane and must dodge into the opposite one)."}
obstacles.closures: {type: int, min: 0, max: 1000, description: "Lanes closed at their mouth (road works): a barrier across the whole lane, obstacles.closure_inset_m past the clearing point of the crossroad it leaves, each on a street of its own without a parked car, on no trip's first or last lane, with a way around it, and where every car coming to that crossroad sees it (sensor.range_m) before it must decide to enter. A car that sees one takes another way (D* Lite, counted as replans). Needs a sensor that sees that far: with the default vehicle, sensor.range_m of 40 m or more (the 30 m default sees no barrier in time, and a count above 0 is refused naming sensor.range_m). Seeded by fleet.seed."}
obstacles.closure_inset_m: {type: double, min: 0.0, max: 100.0, unit: m, description: "A closure's barrier stands this far past its lane's clearing point (clear of every turn through the crossroad)."}
obstacles.clear_of_crossroads_m: {type: double, min: 0.0, max: 500.0, unit: m, description: "Clear road between an obstacle and the stop line and clearing point at either end of its lane, so a car that dodges is back in its lane before it has to stop for the crossroad."}

sensor.range_m: {type: double, min: 1.0, max: 200.0, unit: m, description: "Onboard range sensor (a planar scan from the front bumper): longest measured distance."}
sensor.rays: {type: int, min: 3, max: 3600, description: "Rays per scan, evenly spread over the field of view."}
sensor.fov_rad: {type: double, min: 0.1, max: 6.2832, unit: rad, description: "Field of view, centred on the heading."}
sensor.noise_sd_m: {type: double, min: 0.0, max: 1.0, unit: m, description: "Gaussian noise of a measured range."}
sensor.rate_hz: {type: double, min: 0.5, max: 100.0, unit: "Hz (sim)", description: "Scans per simulated second (only while a static obstacle is within sensor range: a scan without a return changes nothing a blocked test sees)."}

occupancy.resolution_m: {type: double, min: 0.05, max: 2.0, unit: m, description: "Side of an OctoMap cell of the onboard occupancy grid."}
occupancy.shadow_depth_m: {type: double, min: 0.0, max: 20.0, unit: m, description: "Unknown cells up to this far behind a return count as occupied (the unseen back of a parked car)."}
occupancy.clear_range_m: {type: double, min: 0.0, max: 200.0, unit: m, description: "A ray without a return clears the grid cells it passes up to this distance only (0 = sensor.range_m); a ray with one clears up to its return. Clearing is what an insertion costs (bench_escape: 8 ms a scan to 30 m, 25 ms to 50 m)."}
occupancy.keep_radius_m: {type: double, min: 10.0, max: 1000.0, unit: m, description: "Cells further than this from the car are forgotten (bounded memory)."}

escape.planner: {type: enum, values: [rrt, sst], description: "OMPL control planner of the sensor-driven escape (Dodge): rrt (ompl::control::RRT, fastest to a first solution) or sst."}
escape.solve_time_s: {type: double, min: 0.005, max: 5.0, unit: "wall s", description: "Budget of one escape solve (OMPL's timed termination)."}
escape.goal_heading_tolerance_rad: {type: double, min: 0.01, max: 1.0, unit: rad, description: "An escape ends with the car's heading this close to its lane's, now and once its steering is centred at full rate (the turn still made while the wheels straighten)."}
escape.goal_position_tolerance_m: {type: double, min: 0.05, max: 5.0, unit: m, description: "An escape ends with the rear axle this close to its lane's centre line and to the goal stretch."}
escape.goal_speed_tolerance_mps: {type: double, min: 0.1, max: 40.0, unit: m/s, description: "An escape ends with a speed this close to the goal speed (max(2, the car's speed at the start)); a wide tolerance lets it end at any speed, from which Tiji takes over."}
escape.goal_stretch_m: {type: double, min: 0.0, max: 100.0, unit: m, description: "The escape may end anywhere on this stretch of the lane, beginning escape.goal_clear_m past the last blocked pose (a stretch, not a point, is what lets the RRT succeed within its budget: bench_escape)."}
escape.goal_clear_m: {type: double, min: 0.0, max: 50.0, unit: m, description: "The goal stretch begins this far (rear axle, along the lane) past the last pose of the car that the grid blocks."}
escape.body_margin_m: {type: double, min: 0.0, max: 2.0, unit: m, description: "The car's footprint is grown by this in every test against the occupancy grid (blocked lane, escape states)."}
escape.abort_margin_m: {type: double, min: 0.0, max: 2.0, unit: m, description: "An escape being driven is replaced only if its rest meets the grid with the footprint grown by this (smaller) margin; a replacement may start from a pose blocked only with escape.body_margin_m (the grid grows by a cell or two as the car passes the obstacle)."}
escape.dodge_range_m: {type: double, min: 2.0, max: 200.0, unit: m, description: "An escape is planned once the first blocked pose is this close ahead of the rear axle; before that the car only brakes for the block."}
escape.standoff_m: {type: double, min: 0.0, max: 100.0, unit: m, description: "Waiting to dodge (oncoming traffic, a failed solve), the car keeps its rear axle this far before the first blocked pose: it drives forward only, and an escape from right behind a parked car does not exist."}
escape.left_m: {type: double, min: 0.0, max: 20.0, unit: m, description: "An escape keeps the car's rear axle and front at most this far left of its lane's centre line (into the opposite lane)."}
escape.right_m: {type: double, min: 0.0, max: 20.0, unit: m, description: "... and at most this far right of it."}
escape.retry_s: {type: double, min: 0.05, max: 60.0, unit: "s (sim)", description: "After an escape that could not be planned (or not started: oncoming traffic), the next attempt comes this much later."}
escape.oncoming_clear_m: {type: double, min: 0.0, max: 1000.0, unit: m, description: "A dodge starts only when no vehicle heard coming the other way (or dodging ahead of us) is within this distance plus the escape's duration times the car's top speed, and nobody crossing or turning within 25 m: the escape borrows the opposite lane, and only the CDL's picture says who is coming (silent cars count where they would be by now, until the picture forgets them after 30 s)."}

observer.collision_margin_m: {type: double, min: 0.0, max: 5.0, unit: m, description: "Footprints are grown by this margin before the ground-truth collision test."}
observer.trace: {type: bool, description: "Write every received state to trace.jsonl and every coordination message (routes, orders, ACKs, slots, releases) to protocol.jsonl, for replay and tests."}
observer.settle_s: {type: double, min: 0.0, max: 60.0, unit: "wall s", description: "After the last agent ended, keep listening this long for late states."}

log.level: {type: enum, values: [trace, debug, info, warn, error, off], description: "spdlog level of every process."}

run.out_dir: {type: string, description: "Folder for this process's outputs (stats, summary, trace); \"\" = none. Set by deploy/fleet."}
