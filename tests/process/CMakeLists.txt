# Process-level tests: real executables and deploy/fleet on loopback, each bounded in time,
# cleaning up its children by PID. Fleets run one at a time (RUN_SERIAL): they need the cores.
set(PROC_ENV "COOPNAV_BUILD_DIR=${CMAKE_BINARY_DIR}")
set(PROC_DIR ${CMAKE_CURRENT_SOURCE_DIR})

foreach(vendor fastdds cyclonedds mixed)
  add_test(NAME Fleet.TwentyVehicles.${vendor}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_fleet.py --vendor ${vendor}
                   --out ${CMAKE_BINARY_DIR}/test-output/fleet-${vendor})
  set_tests_properties(Fleet.TwentyVehicles.${vendor} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 420 RUN_SERIAL TRUE LABELS "process;fleet")
endforeach()

# The real OSM city (skipped where ../shared/maps is absent): 20 vehicles, 2 owners.
add_test(NAME Fleet.Krems.mixed
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_fleet.py --vendor mixed
                 --map ${COOPNAV_SHARED_MAPS_DIR}/krems.osm
                 --set fleet.infrastructure=2 --set fleet.max_route_m=800
                 --out ${CMAKE_BINARY_DIR}/test-output/fleet-krems-mixed)
set_tests_properties(Fleet.Krems.mixed PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 420 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS "process;fleet")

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
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 200 RUN_SERIAL TRUE LABELS "process;fleet")
endforeach()

foreach(case bad_input help signals config_doc)
  add_test(NAME Executables.${case}
           COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_executables.py ${case})
  set_tests_properties(Executables.${case} PROPERTIES
    ENVIRONMENT "${PROC_ENV}" TIMEOUT 240 LABELS process)
endforeach()

# deploy/experiment in CI-short form: N = 6, 12 x 2 runs on the built-in city, trips <= 300 m;
# results.csv, results.md and the plots (needs python3-matplotlib, from deploy/install-deps.sh).
add_test(NAME Experiment.ShortSweepOnBuiltInCity
         COMMAND ${Python3_EXECUTABLE} ${PROC_DIR}/test_experiment.py
                 --out ${CMAKE_BINARY_DIR}/test-output/experiment-short)
set_tests_properties(Experiment.ShortSweepOnBuiltInCity PROPERTIES
  ENVIRONMENT "${PROC_ENV}" TIMEOUT 480 RUN_SERIAL TRUE LABELS "process;fleet")
