coopnav_add_gtest(test_sensing SOURCES test_range_sensor.cpp LIBS coopnav::sensing)
