coopnav_add_gtest(test_planning_params SOURCES test_planning_params.cpp LIBS coopnav::runtime)
coopnav_add_gtest(test_fleet SOURCES test_fleet.cpp LIBS coopnav::runtime)
coopnav_add_gtest(test_runtime_locality SOURCES test_locality.cpp LIBS coopnav::runtime)
