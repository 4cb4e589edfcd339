# coopnav_scenario: who drives where and when. Every process derives the same trips from
# the same map and seed, so no scenario file has to be shipped between processes.
add_library(coopnav_scenario src/scenario.cpp src/obstacles.cpp)
add_library(coopnav::scenario ALIAS coopnav_scenario)
target_include_directories(coopnav_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_scenario PUBLIC coopnav::map coopnav::routing)
