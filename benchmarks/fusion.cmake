# Fusion: the IMU-centric estimator's per-sweep time (deskew, registration, gate, smoother update)
# side by side with LidarOdometry alone on the same simulated sweeps, in one run.
if(TARGET strata_frontends_fusion)
  strata_add_benchmark(bench_fusion fusion/bench_fusion.cpp LIBS strata_frontends_fusion strata_frontends_lidar)
endif()
# The estimator over a long simulated run (default room, 3600 s) fed in process, no files: per-update
# time and memory (RSS, heap, run-long records vs the rest) per bin of data.
if(TARGET strata_frontends_fusion)
  strata_add_benchmark(bench_long_run fusion/bench_long_run.cpp LIBS strata_frontends_fusion)
endif()
