# The observer: ground truth of a run (collisions between footprints) and its record (trace,
# counters). It only listens; nothing in the fleet depends on it.
add_library(coopnav_observer src/collision_monitor.cpp)
add_library(coopnav::observer ALIAS coopnav_observer)
target_include_directories(coopnav_observer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_observer PUBLIC coopnav::kinematics coopnav_wire)

add_executable(coopnav-observer src/main.cpp)
target_link_libraries(coopnav-observer PRIVATE coopnav::observer coopnav::runtime
  nlohmann_json::nlohmann_json)
