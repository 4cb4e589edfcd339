# coopnav_conflict: conflict regions between itineraries, non-return points, time windows
# (thesis §5.3, eq. 5.28-5.33). Geometry only; no dependency on tiji yet.
add_library(coopnav_conflict src/conflict.cpp src/windows.cpp)
add_library(coopnav::conflict ALIAS coopnav_conflict)
target_include_directories(coopnav_conflict PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_conflict PUBLIC coopnav::map)
