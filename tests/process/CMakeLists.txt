# Process-level tests: real executables and deploy/fleet on loopback, each bounded in time,
# cleaning up its children by PID. Fleets run one at a time (RUN_SERIAL): they need the cores.
set(PROC_ENV "COOPNAV_BUILD_DIR=${CMAKE_BINARY_DIR}")
set(PROC_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Trips up to 400 m: the built-in city's longest (675 m) set the run's length alone (119 s of
# 124 s), 40 s more per vendor than the others need; 500 m until session 26 (90 s of sim time,
# the last arrival a 485 m trip), cut for CI's time. Mixed vendors in one fleet are the Krems
# obstacle fleet below (and Soak, Crash, Protocol), which keeps CI's time. The Fast DDS fleet
# discovers through coopnav-discovery-server (dds.fastdds_discovery=server); the other
# Fast DDS fleets (Protocol, Soak, Crash, Security) by the default, multicast.
set(FLEET_DISCOVERY_fastdds --set dds.fastdds_discovery=server)
set(FLEET_DISCOVERY_cyclonedds)
foreach(vendor fastdds cyclonedds)
  add_test(NAME Fleet.TwentyVehicles.${vendor}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_fleet.py --vendor ${vendor}
                   --set fleet.max_route_m=400 ${FLEET_DISCOVERY_${vendor}}
                   --out ${CMAKE_BINARY_DIR}/test-output/fleet-${vendor})
  set_tests_properties(Fleet.TwentyVehicles.${vendor} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 420 RUN_SERIAL TRUE LABELS "process;fleet")
endforeach()

# The sensor-driven layer in the fleet: parked cars and closed lanes (a 50 m sensor, which
# closures need) on the built-in city; and the W5 fleet on the real city (skipped where
# ../shared/maps is absent): 50 vehicles, 20 parked cars, 2 owners, mixed vendors. It replaces
# the Krems fleet without obstacles (20 vehicles, the same owners and vendors), which it covers,
# to keep CI's time. Not with closures: a 50 m sensor on 50 Krems cars tripled the scans and the
# missed control deadlines (real-time factor 0.84-0.87 against 0.94; docs/PERFORMANCE.md).
add_test(NAME Fleet.Obstacles.cyclonedds
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_fleet.py --vendor cyclonedds --obstacles 8
                 --closures 3 --set sensor.range_m=50
                 --out ${CMAKE_BINARY_DIR}/test-output/fleet-obstacles)
set_tests_properties(Fleet.Obstacles.cyclonedds PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 420 RUN_SERIAL TRUE LABELS "process;fleet")
add_test(NAME Fleet.KremsObstacles.mixed
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_fleet.py --vendor mixed
                 --map ${COOPNAV_SHARED_MAPS_DIR}/krems.osm --obstacles 20
                 --set fleet.vehicles=50 --set fleet.infrastructure=2 --set fleet.max_route_m=800
                 --set fleet.timeout_s=480 --timeout 560
                 --out ${CMAKE_BINARY_DIR}/test-output/fleet-krems-obstacles-mixed)
# Disabled from session 12 to 18 (a collision or a car never ordered in one CI run of two, on
# real-time factors of 0.86-0.94); since the liveliness change (81074b8) the fleet runs at
# 0.996-0.999 here and passed 4 of 4 (seeds 1, 1, 2, 3; docs/PERFORMANCE.md, "The Krems obstacle
# fleet at real time").
set_tests_properties(Fleet.KremsObstacles.mixed PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS "process;fleet")

# The vehicles' lower priority reaches the scheduler (their nice and their session's autogroup).
add_test(NAME Fleet.VehiclePriority COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_priority.py)
set_tests_properties(Fleet.VehiclePriority PROPERTIES ENVIRONMENT "${PROC_ENV}" TIMEOUT 60 LABELS "process")

# A child that ignores SIGTERM is SIGKILLed after the grace, its threads' stacks taken first.
add_test(NAME Fleet.HungChildIsKilledWithItsStacks COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_hung_child.py)
set_tests_properties(Fleet.HungChildIsKilledWithItsStacks PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS "process")

# Sim time 0 comes fleet.start_allowance_s after the first start (sized from N when 0), and
# fleet.timeout_s counts from sim time 0.
add_test(NAME Fleet.StartAllowance
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_start_allowance.py
                 --out ${CMAKE_BINARY_DIR}/test-output/start-allowance)
set_tests_properties(Fleet.StartAllowance PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 120 RUN_SERIAL TRUE LABELS "process;fleet")

# Protocol: an agent that never hears orders is treated as a dynamic obstacle (mixed vendors).
add_test(NAME Protocol.SilentAgentIsTreatedAsDynamicObstacle
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_protocol.py --vendor mixed
                 --out ${CMAKE_BINARY_DIR}/test-output/protocol-silent-agent)
set_tests_properties(Protocol.SilentAgentIsTreatedAsDynamicObstacle PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 300 RUN_SERIAL TRUE LABELS "process;fleet")

# Protocol: two agents meeting at one crossroad (pinned trips, fleet.trips) are ordered by its
# owner and never overlap in the region (per vendor, and mixed).
foreach(vendor fastdds cyclonedds mixed)
  add_test(NAME Protocol.TwoCarsAtOneCrossroadAreOrdered.${vendor}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_protocol_crossing.py --vendor ${vendor}
                   --out ${CMAKE_BINARY_DIR}/test-output/protocol-crossing-${vendor})
  set_tests_properties(Protocol.TwoCarsAtOneCrossroadAreOrdered.${vendor} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 240 RUN_SERIAL TRUE LABELS "process;fleet")
endforeach()

# The replay viewer in headless chromium on a short recorded run (deploy/fleet view); the
# screenshot stays in test-output/viewer/viewer.png. Without chromium: FAIL where CI is set,
# SKIPPED elsewhere.
add_test(NAME Viewer.ReplaysARecordedRun
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_viewer.py
                 --out ${CMAKE_BINARY_DIR}/test-output/viewer)
set_tests_properties(Viewer.ReplaysARecordedRun PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 360 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS "process;fleet;viewer")

# DDS Security (security.enabled), per vendor (mixed secure sessions are broken upstream,
# cyclonedds#1547): a secure 6-vehicle fleet arrives; a peer without credentials hears nothing
# and is not heard; a vehicle identity's order writer is refused; bad security input is one
# line and exit code 2.
foreach(vendor fastdds cyclonedds)
  add_test(NAME Security.Fleet.${vendor}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_security.py fleet --vendor ${vendor}
                   --out ${CMAKE_BINARY_DIR}/test-output/security-fleet-${vendor})
  set_tests_properties(Security.Fleet.${vendor} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 260 RUN_SERIAL TRUE LABELS "process;fleet;security")
  add_test(NAME Security.Isolation.${vendor}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_security.py isolation --vendor ${vendor}
                   --out ${CMAKE_BINARY_DIR}/test-output/security-isolation-${vendor})
  set_tests_properties(Security.Isolation.${vendor} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 150 RUN_SERIAL TRUE LABELS "process;security")
  add_test(NAME Security.BadConfig.${vendor}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_security.py config --vendor ${vendor}
                   --out ${CMAKE_BINARY_DIR}/test-output/security-config-${vendor})
  set_tests_properties(Security.BadConfig.${vendor} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 150 LABELS "process;security")
endforeach()

foreach(case bad_input help signals config_doc)
  add_test(NAME Executables.${case}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_executables.py ${case})
  set_tests_properties(Executables.${case} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 240 LABELS process)
endforeach()

# The CI soak (W7): about 90 simulated seconds of traffic (16 vehicles) under 20 % drop, 0-300 ms
# lateness, 5 % duplicates and reordering on every topic, per vendor and mixed: no collision,
# every agent arrives. deploy/soak runs the long version with baselines. Two minutes until
# session 26, when CI's 40 minutes ran 33 s short of margin.
foreach(vendor fastdds cyclonedds mixed)
  add_test(NAME Soak.FaultsOnEveryTopic.${vendor}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_soak.py --vendor ${vendor}
                   --out ${CMAKE_BINARY_DIR}/test-output/soak-${vendor})
  set_tests_properties(Soak.FaultsOnEveryTopic.${vendor} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 600 RUN_SERIAL TRUE LABELS "process;fleet;soak")
endforeach()

# Network-level faults (W7): the fleet split across network namespaces the test makes (owners
# and observer in one, vehicles in two more, veth to a bridge), mixed vendors; the same under tc
# netem (SKIPPED on a kernel without sch_netem, such as the development VMs'); and SIGTERM or
# SIGKILL of the driver leaves no namespace or process behind. Needs root (CI is).
foreach(case split netem cleanup)
  add_test(NAME Netns.${case}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_netns.py ${case}
                   --out ${CMAKE_BINARY_DIR}/test-output/netns-${case})
  set_tests_properties(Netns.${case} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 480 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS "process;fleet;soak;netns")
endforeach()

# Crashes (W7): SIGKILL an owner mid-run (a standby takes its crossroads over within the
# stated bound; in the same run the other owner is SIGSTOPped for 18 s, past its lease: the
# standby takes its crossroads too, and back it gives them up) and an agent mid-trip (it stays an obstacle where it would have come to rest;
# the others arrive; in the same run another vehicle is SIGSTOPped for 18 s, beyond the
# participant lease: its car makes its emergency stop over the stall instead of standing still
# at speed, and its process rejoins the domain and is heard again). Mixed vendors.
foreach(case owner vehicle)
  add_test(NAME Crash.Kill.${case}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_crash.py ${case} --vendor mixed
                   --out ${CMAKE_BINARY_DIR}/test-output/crash-${case})
  set_tests_properties(Crash.Kill.${case} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 450 RUN_SERIAL TRUE LABELS "process;fleet;crash")
endforeach()

# Hostile wire input (W7): a peer sends foreign orders, slots and heartbeats, impossible slots
# and replays into a running fleet; every agent still arrives and the refusals are counted.
add_test(NAME Hostile.PeerIsIgnoredByTheFleet
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_hostile.py --vendor fastdds
                 --out ${CMAKE_BINARY_DIR}/test-output/hostile)
set_tests_properties(Hostile.PeerIsIgnoredByTheFleet PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 320 RUN_SERIAL TRUE LABELS "process;fleet")
# deploy/experiment in CI-short form: N = 4, 8 x 2 runs on the built-in city, trips <= 200 m (150 m minimum);
# results.csv, results.md and the plots (needs python3-matplotlib, from deploy/install-deps.sh).
add_test(NAME Experiment.ShortSweepOnBuiltInCity
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_experiment.py
                 --out ${CMAKE_BINARY_DIR}/test-output/experiment-short)
set_tests_properties(Experiment.ShortSweepOnBuiltInCity PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 480 RUN_SERIAL TRUE LABELS "process;fleet")
# deploy/bench-scale (W8) on one tiny fleet (8 vehicles, grid:3x3, Cyclone): every column of
# its table filled and sane, the plot written; the real measurements are docs/PERFORMANCE.md.
add_test(NAME BenchScale.SmallFleetReportsEveryColumn
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_bench_scale.py
                 --out ${CMAKE_BINARY_DIR}/test-output/bench-scale)
set_tests_properties(BenchScale.SmallFleetReportsEveryColumn PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 240 RUN_SERIAL TRUE LABELS "process;fleet")
