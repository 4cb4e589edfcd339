coopnav_add_gtest(test_locality SOURCES test_tiling.cpp LIBS coopnav::locality)
