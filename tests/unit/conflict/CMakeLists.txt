coopnav_add_gtest(test_conflict SOURCES test_conflict.cpp test_windows.cpp LIBS coopnav::conflict)
