# coopnav_traffic: what one process knows of the others, built from the vehicles' broadcast
# states and route announcements, and who owns which crossroad from the owners' heartbeats
# (plain wire types; no DDS here).
add_library(coopnav_traffic src/traffic_picture.cpp src/ownership_table.cpp)
add_library(coopnav::traffic ALIAS coopnav_traffic)
target_include_directories(coopnav_traffic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_traffic PUBLIC coopnav::core coopnav_wire)
