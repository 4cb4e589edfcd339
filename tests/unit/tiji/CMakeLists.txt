coopnav_add_gtest(test_tiji SOURCES test_tiji.cpp LIBS coopnav::tiji)
