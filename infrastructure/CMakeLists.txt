# The infrastructure side: coopnav_infrastructure holds the crossroad owner's logic without
# the middleware (unit tested directly); coopnav-infrastructure is the process around it.
# The observer (observer/) watches the run from outside the cars: ground truth and summary.
add_library(coopnav_infrastructure src/crossroad_owner.cpp)
add_library(coopnav::infrastructure ALIAS coopnav_infrastructure)
target_include_directories(coopnav_infrastructure PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_infrastructure
  PUBLIC coopnav::traffic coopnav::priority coopnav::conflict coopnav_wire)

add_executable(coopnav-infrastructure src/main.cpp)
target_link_libraries(coopnav-infrastructure PRIVATE coopnav::infrastructure coopnav::runtime
  nlohmann_json::nlohmann_json)

add_subdirectory(observer)
add_subdirectory(discovery_server)
