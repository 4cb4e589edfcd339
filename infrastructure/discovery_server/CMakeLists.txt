# The fleet's Fast DDS discovery server (dds.fastdds_discovery): one participant, no endpoints.
add_executable(coopnav-discovery-server src/main.cpp)
target_link_libraries(coopnav-discovery-server PRIVATE coopnav::runtime)
