# Not a test: prints a Markdown table of the SDL escape on a seeded set of blocking situations
# (range scans -> OctoMap grid -> OMPL control planner checked against the grid), and of the
# sensor / grid costs per scan. Run: build/bin/bench_escape [--cases 200] [--budget-ms 200]
coopnav_add_benchmark(bench_escape SOURCES bench_escape.cpp
  LIBS coopnav::escape coopnav::occupancy coopnav::sensing CLI11::CLI11)
