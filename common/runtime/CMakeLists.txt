# Process support shared by every executable: command line, configuration, logging,
# signals, the fleet clock and ticker, the fleet's map and trips, and the mapping from
# configuration to middleware settings and to the planners' parameters.
add_library(coopnav_runtime STATIC src/process.cpp src/fleet.cpp src/planning_params.cpp src/locality.cpp)
add_library(coopnav::runtime ALIAS coopnav_runtime)
target_include_directories(coopnav_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_runtime
  PUBLIC coopnav::config coopnav::core coopnav::middleware coopnav::map coopnav::scenario
         coopnav::kinematics coopnav::tiji coopnav::locality
         CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
