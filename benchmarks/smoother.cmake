# Fixed-lag smoothing: steady-state time per update, and a 100 000-step run (per-update time, window
# size and resident memory at the start and the end of the run).
strata_add_benchmark(bench_fixed_lag smoother/bench_fixed_lag.cpp LIBS benchmark::benchmark)
target_include_directories(bench_fixed_lag PRIVATE ${PROJECT_SOURCE_DIR}/tests/smoother)
# Incremental smoother: one update per pose against a warm-started batch re-solve of the whole
# graph, and whole one-pose-at-a-time replays of sphere2500 and w20000.
if(TARGET strata_frontends_datasets)  # the pose-graph replay driver
  strata_add_benchmark(bench_incremental smoother/bench_incremental.cpp LIBS strata_frontends_datasets benchmark::benchmark)
  target_include_directories(bench_incremental PRIVATE ${PROJECT_SOURCE_DIR}/tests/smoother)
endif()
