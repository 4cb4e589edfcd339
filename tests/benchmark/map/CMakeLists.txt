# Plain program (prints a Markdown table): per-query latency distributions (median, p99) and
# per-map import time / peak memory do not fit Google Benchmark's mean-per-iteration model.
coopnav_add_benchmark(bench_map SOURCES bench_map.cpp LIBS coopnav::routing coopnav::map)
