coopnav_add_gtest(test_platoon SOURCES test_l_psi.cpp LIBS coopnav::platoon)
