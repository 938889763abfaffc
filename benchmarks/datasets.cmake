# Dataset tools: simulator sensor rendering, alignment (vs Eigen::umeyama as the reference), parsing.
if(TARGET strata_frontends_datasets)
  strata_add_benchmark(bench_datasets datasets/bench_datasets.cpp LIBS strata_frontends_datasets benchmark::benchmark)
endif()
