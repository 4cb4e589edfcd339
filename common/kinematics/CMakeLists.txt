add_library(coopnav_kinematics src/car_model.cpp src/footprint.cpp)
add_library(coopnav::kinematics ALIAS coopnav_kinematics)
target_include_directories(coopnav_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_kinematics PUBLIC coopnav::core Eigen3::Eigen)
