coopnav_add_gtest(test_traffic SOURCES test_traffic_picture.cpp test_ownership_table.cpp LIBS coopnav::traffic)
