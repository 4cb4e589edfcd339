# Not a test: prints a Markdown table comparing Tiji, DL-Tiji and OMPL's control RRT on the same
# fixed, seeded set of local problems (along Krems itineraries when ../shared/maps is there).
# Run: build/bin/bench_tiji [--map FILE.osm] [--ompl-budget-ms 5] [--quick] [--no-ompl] [--set tiji.KEY=V]
coopnav_add_benchmark(bench_tiji SOURCES bench_tiji.cpp LIBS coopnav::tiji coopnav::escape coopnav::scenario coopnav::runtime)
