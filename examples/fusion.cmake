# The IMU-centric estimator on EuRoC-layout datasets.
if(TARGET strata_frontends_fusion)
  strata_add_example(vlio_run fusion/vlio_run.cpp LIBS strata_frontends_fusion)
endif()
if(TARGET strata_frontends_fusion)
  strata_add_example(vio_tracks fusion/vio_tracks.cpp LIBS strata_frontends_fusion)
endif()
