coopnav_add_gtest(test_tiji
  SOURCES test_tiji.cpp test_corridor.cpp test_dl_tiji.cpp test_setup.cpp test_itinerary_corridor.cpp
          test_lane_exits.cpp
  LIBS coopnav::tiji coopnav::scenario)
