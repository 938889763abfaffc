# Fixed-lag smoothing: steady-state time per update, and a 10 000-step run (per-update time, window
# size and resident memory at the start and the end of the run).
strata_add_benchmark(bench_fixed_lag smoother/bench_fixed_lag.cpp LIBS benchmark::benchmark)
target_include_directories(bench_fixed_lag PRIVATE ${PROJECT_SOURCE_DIR}/tests/smoother)
