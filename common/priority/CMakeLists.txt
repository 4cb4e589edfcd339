# coopnav_priority: the crossing order over all k! permutations and the time slots (§5.4.2-3).
add_library(coopnav_priority src/crossing_order.cpp src/travel_time.cpp)
add_library(coopnav::priority ALIAS coopnav_priority)
target_include_directories(coopnav_priority PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
