coopnav_add_gtest(test_scenario SOURCES test_scenario.cpp test_obstacles.cpp LIBS coopnav::scenario)
