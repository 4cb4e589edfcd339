# coopnav_sensing: the simulated onboard range sensor. It casts rays against the ground-truth
# shapes near the car; the planner sees only its scans (through common/occupancy).
add_library(coopnav_sensing src/range_sensor.cpp)
add_library(coopnav::sensing ALIAS coopnav_sensing)
target_include_directories(coopnav_sensing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_sensing PUBLIC coopnav::kinematics)
