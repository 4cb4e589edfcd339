coopnav_add_gtest(test_occupancy SOURCES test_occupancy_grid.cpp LIBS coopnav::occupancy)
