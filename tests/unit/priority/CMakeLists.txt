coopnav_add_gtest(test_priority SOURCES test_travel_time.cpp test_crossing_order.cpp
  LIBS coopnav::priority)
