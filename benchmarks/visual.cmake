# Visual frontend: per-stage time of LUT, detection, tracking, RANSAC and LiDAR depth, and a
# VINS-Mono-style OpenCV tracker on the same frames as the reference (CLI11 is header-only).
if(TARGET strata_frontends_visual)
  strata_add_benchmark(bench_visual visual/bench_visual.cpp LIBS strata_frontends_visual)
endif()
