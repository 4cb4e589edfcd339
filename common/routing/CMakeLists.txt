# coopnav_routing: A*, Dijkstra and D* Lite on the Topological Graph (thesis §5.2).
add_library(coopnav_routing src/routing.cpp src/dstar_lite.cpp)
add_library(coopnav::routing ALIAS coopnav_routing)
target_include_directories(coopnav_routing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_routing PUBLIC coopnav::map)
