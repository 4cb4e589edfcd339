# coopnav_occupancy: the car's occupancy grid (OctoMap OcTree, one layer) built from its range
# scans, and the swept-footprint query of a trajectory. OctoMap stays PRIVATE.
add_library(coopnav_occupancy src/occupancy_grid.cpp)
add_library(coopnav::occupancy ALIAS coopnav_occupancy)
target_include_directories(coopnav_occupancy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(coopnav_occupancy SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(coopnav_occupancy PUBLIC coopnav::sensing coopnav::kinematics
  PRIVATE ${OCTOMAP_LIBRARIES})
