# Order -> ACK round trip between two processes over the middleware interface.
if(TARGET coopnav::runtime)
  add_executable(bench_round_trip bench_round_trip.cpp)
  target_link_libraries(bench_round_trip PRIVATE coopnav::runtime)
endif()
