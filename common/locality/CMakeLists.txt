# coopnav_locality: the city cut into square tiles, one DDS partition name per tile, so that a
# process hears only the tiles near it (docs/ARCHITECTURE.md "Who hears whom"). No DDS here.
add_library(coopnav_locality src/tiling.cpp)
add_library(coopnav::locality ALIAS coopnav_locality)
target_include_directories(coopnav_locality PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_locality PUBLIC coopnav::core coopnav::map)
