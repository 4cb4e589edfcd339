# coopnav::vehicle exists only when the processes are built (COOPNAV_WITH_PROCESSES).
if(TARGET coopnav::vehicle)
  coopnav_add_gtest(test_onboard SOURCES test_onboard.cpp test_platooning.cpp test_lane_exit_rule.cpp
    LIBS coopnav::vehicle)
  coopnav_add_gtest(test_dodge SOURCES test_dodge.cpp LIBS coopnav::vehicle)
  coopnav_add_gtest(test_discovery_gate SOURCES test_discovery_gate.cpp LIBS coopnav::vehicle)
  coopnav_add_gtest(test_stop_lines_driven SOURCES test_stop_lines_driven.cpp LIBS coopnav::vehicle)
endif()
if(TARGET coopnav::vehicle AND TARGET coopnav::infrastructure)
  coopnav_add_gtest(test_wire_fuzz SOURCES test_wire_fuzz.cpp
    LIBS coopnav::vehicle coopnav::infrastructure)
  coopnav_add_gtest(test_krems_standoffs SOURCES test_krems_standoffs.cpp
    LIBS coopnav::vehicle coopnav::infrastructure)
  coopnav_add_gtest(test_onboard_with_owner SOURCES test_onboard_with_owner.cpp
    LIBS coopnav::vehicle coopnav::infrastructure)
endif()
