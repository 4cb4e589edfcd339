# The only library that includes OMPL headers; OMPL stays PRIVATE (the public header is OMPL-free).
add_library(coopnav_escape src/kinodynamic_planner.cpp)
add_library(coopnav::escape ALIAS coopnav_escape)
target_include_directories(coopnav_escape PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(coopnav_escape SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(coopnav_escape PUBLIC coopnav::kinematics PRIVATE ${OMPL_LIBRARIES})
