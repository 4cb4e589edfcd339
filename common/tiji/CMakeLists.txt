add_library(coopnav_tiji
  src/corridor.cpp
  src/corridor_builder.cpp
  src/tiji.cpp
  src/dl_tiji.cpp
  src/itinerary_corridor.cpp
  src/lane_exits.cpp
  src/local_planner.cpp
  src/setup.cpp)
add_library(coopnav::tiji ALIAS coopnav_tiji)
target_include_directories(coopnav_tiji PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_tiji PUBLIC coopnav::kinematics coopnav::map coopnav::core Eigen3::Eigen)
