# Not a test: prints a Markdown table comparing Tiji, DL-Tiji and OMPL's control RRT on the same
# fixed, seeded set of local problems. Run: build/bin/bench_tiji [--ompl-budget-ms 5] [--quick]
coopnav_add_benchmark(bench_tiji SOURCES bench_tiji.cpp LIBS coopnav::tiji coopnav::escape)
