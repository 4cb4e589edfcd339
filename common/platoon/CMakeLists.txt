# coopnav_platoon: l-psi leader-follower control of a platoon (thesis §5.4.5, eq 5.40-5.42).
add_library(coopnav_platoon src/l_psi.cpp)
add_library(coopnav::platoon ALIAS coopnav_platoon)
target_include_directories(coopnav_platoon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_platoon PUBLIC coopnav::core)
