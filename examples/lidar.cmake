if(TARGET strata_frontends_lidar)
  strata_add_example(lidar_registration lidar/lidar_registration.cpp LIBS strata_frontends_lidar)
  strata_add_example(lidar_odometry lidar/lidar_odometry.cpp LIBS strata_frontends_lidar)
endif()
