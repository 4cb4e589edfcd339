add_library(coopnav_core src/angles.cpp src/sim_clock.cpp)
add_library(coopnav::core ALIAS coopnav_core)
target_include_directories(coopnav_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_core PUBLIC Eigen3::Eigen)
