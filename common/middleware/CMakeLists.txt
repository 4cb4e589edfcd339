# The middleware: one typed pub/sub interface (include/), two backends, each the only place
# that includes its vendor's headers and links its vendor PRIVATE (rmw_cyclonedds style).
add_library(coopnav_mw_fastdds STATIC fastdds/fastdds_participant.cpp)
target_include_directories(coopnav_mw_fastdds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_mw_fastdds PUBLIC coopnav::wire PRIVATE coopnav_idl_fastdds fastrtps fastcdr)

add_library(coopnav_mw_cyclonedds STATIC cyclonedds/cyclonedds_participant.cpp)
target_include_directories(coopnav_mw_cyclonedds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_mw_cyclonedds PUBLIC coopnav::wire PRIVATE coopnav_idl_cyclonedds CycloneDDS::ddsc)

add_library(coopnav_middleware STATIC
  src/vendor.cpp src/qos.cpp src/topics.cpp src/fault_injector.cpp src/make_participant.cpp)
add_library(coopnav::middleware ALIAS coopnav_middleware)
target_include_directories(coopnav_middleware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_middleware PUBLIC coopnav::wire PRIVATE coopnav_mw_fastdds coopnav_mw_cyclonedds)
