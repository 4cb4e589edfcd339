# The vehicle: coopnav_vehicle holds the onboard stack without the middleware (unit tested
# directly); coopnav-vehicle is the process that wires it to DDS.
add_library(coopnav_vehicle src/discovery_gate.cpp src/onboard.cpp src/platooning.cpp src/sensor_layer.cpp)
add_library(coopnav::vehicle ALIAS coopnav_vehicle)
target_include_directories(coopnav_vehicle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_vehicle
  PUBLIC coopnav::map coopnav::routing coopnav::scenario coopnav::traffic coopnav::priority coopnav::platoon
         coopnav::kinematics coopnav::tiji coopnav::sensing coopnav::occupancy coopnav::escape
         coopnav_wire)

add_executable(coopnav-vehicle src/main.cpp)
target_link_libraries(coopnav-vehicle PRIVATE coopnav::vehicle coopnav::runtime
  nlohmann_json::nlohmann_json)
