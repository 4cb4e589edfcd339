coopnav_add_gtest(test_scenario SOURCES test_scenario.cpp LIBS coopnav::scenario)
