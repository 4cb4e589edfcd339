coopnav_add_gtest(test_routing SOURCES test_routing.cpp test_dstar_lite.cpp LIBS coopnav::routing)
