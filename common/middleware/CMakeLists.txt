# The middleware: one typed pub/sub interface (include/), two backends, each the only place
# that includes its vendor's headers and links its vendor PRIVATE (rmw_cyclonedds style).
# Each backend carries its shipped profile, selected by dds.*=builtin (loopback only).
coopnav_embed_files(${CMAKE_CURRENT_BINARY_DIR}/fastdds_profiles.cpp NAMESPACE coopnav::mw
  ENTRIES kBuiltinFastddsProfiles=${PROJECT_SOURCE_DIR}/deploy/dds/fastdds.xml)
coopnav_embed_files(${CMAKE_CURRENT_BINARY_DIR}/cyclonedds_config.cpp NAMESPACE coopnav::mw
  ENTRIES kBuiltinCycloneddsConfig=${PROJECT_SOURCE_DIR}/deploy/dds/cyclonedds.xml)

add_library(coopnav_mw_fastdds STATIC fastdds/fastdds_participant.cpp ${CMAKE_CURRENT_BINARY_DIR}/fastdds_profiles.cpp)
target_include_directories(coopnav_mw_fastdds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_mw_fastdds PUBLIC coopnav::wire PRIVATE coopnav_idl_fastdds fastrtps fastcdr)

add_library(coopnav_mw_cyclonedds STATIC cyclonedds/cyclonedds_participant.cpp ${CMAKE_CURRENT_BINARY_DIR}/cyclonedds_config.cpp)
target_include_directories(coopnav_mw_cyclonedds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_mw_cyclonedds PUBLIC coopnav::wire PRIVATE coopnav_idl_cyclonedds CycloneDDS::ddsc)

add_library(coopnav_middleware STATIC
  src/vendor.cpp src/qos.cpp src/topics.cpp src/fault_injector.cpp src/make_participant.cpp)
add_library(coopnav::middleware ALIAS coopnav_middleware)
target_include_directories(coopnav_middleware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_middleware PUBLIC coopnav::wire PRIVATE coopnav_mw_fastdds coopnav_mw_cyclonedds)
