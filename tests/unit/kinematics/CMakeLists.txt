coopnav_add_gtest(test_car_model SOURCES test_car_model.cpp test_footprint.cpp LIBS coopnav::kinematics)
