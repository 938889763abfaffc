# Fusion: the IMU-centric estimator's per-sweep time (deskew, registration, gate, smoother update)
# side by side with LidarOdometry alone on the same simulated sweeps, in one run.
if(TARGET strata_frontends_fusion)
  strata_add_benchmark(bench_fusion fusion/bench_fusion.cpp LIBS strata_frontends_fusion strata_frontends_lidar)
endif()
