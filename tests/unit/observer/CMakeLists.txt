# coopnav::observer exists only when the processes are built (COOPNAV_WITH_PROCESSES).
if(TARGET coopnav::observer)
  coopnav_add_gtest(test_collision_monitor SOURCES test_collision_monitor.cpp
    LIBS coopnav::observer)
endif()
