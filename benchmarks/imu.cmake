# IMU preintegration: one integrated sample, and one ImuFactor linearisation.
strata_add_benchmark(bench_imu imu/bench_imu.cpp LIBS benchmark::benchmark)
