# IMU examples: IMU + sparse absolute positions fused with IMU factors in a batch smoother.
if(TARGET strata_frontends_imu)
  strata_add_example(imu_fusion imu/imu_fusion.cpp LIBS strata_frontends_imu)
endif()
