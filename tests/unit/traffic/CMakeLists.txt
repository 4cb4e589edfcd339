coopnav_add_gtest(test_traffic SOURCES test_traffic_picture.cpp LIBS coopnav::traffic)
