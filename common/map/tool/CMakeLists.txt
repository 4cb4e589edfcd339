# coopnav-map: inspect, route on and export a city map.
add_executable(coopnav-map src/main.cpp)
target_link_libraries(coopnav-map PRIVATE coopnav::map coopnav::routing CLI11::CLI11)
