# coopnav::infrastructure exists only when the processes are built (COOPNAV_WITH_PROCESSES).
if(TARGET coopnav::infrastructure)
  coopnav_add_gtest(test_crossroad_owner SOURCES test_crossroad_owner.cpp
    LIBS coopnav::infrastructure)
endif()
