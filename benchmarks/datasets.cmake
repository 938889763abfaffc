# Dataset tools: simulator sensor rendering, alignment (vs Eigen::umeyama as the reference), parsing.
strata_add_benchmark(bench_datasets datasets/bench_datasets.cpp LIBS strata_frontends_datasets benchmark::benchmark)
