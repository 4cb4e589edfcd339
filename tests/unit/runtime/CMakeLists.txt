coopnav_add_gtest(test_planning_params SOURCES test_planning_params.cpp LIBS coopnav::runtime)
