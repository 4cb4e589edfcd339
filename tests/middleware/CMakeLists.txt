# The middleware suite: every test here runs against Fast DDS, Cyclone DDS and both mixed
# directions (rmw's call_for_each_rmw_implementation, as separate processes where the
# issue asks for two processes).
add_executable(coopnav-wire-peer wire_peer.cpp)
target_link_libraries(coopnav-wire-peer PRIVATE coopnav::runtime)

coopnav_add_gtest(test_fault_injector SOURCES test_fault_injector.cpp LIBS coopnav::middleware)
coopnav_add_gtest(test_middleware SOURCES test_middleware.cpp LIBS coopnav::middleware coopnav_test_support)
coopnav_add_gtest(test_wire_processes SOURCES test_wire_processes.cpp LIBS coopnav_test_support)
target_compile_definitions(test_wire_processes PRIVATE WIRE_PEER="$<TARGET_FILE:coopnav-wire-peer>")
add_dependencies(test_wire_processes coopnav-wire-peer)

# A participant that sends what the protocol must refuse into a running fleet (Hostile.* in
# tests/process).
add_executable(coopnav-hostile-peer hostile_peer.cpp)
target_link_libraries(coopnav-hostile-peer PRIVATE coopnav::runtime)
