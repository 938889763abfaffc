# The IMU-centric estimator on EuRoC-layout datasets.
if(TARGET strata_frontends_fusion)
  strata_add_example(vlio_run fusion/vlio_run.cpp LIBS strata_frontends_fusion)
endif()
if(TARGET strata_frontends_fusion)
  strata_add_example(gate_confusion fusion/gate_confusion.cpp LIBS strata_frontends_fusion)
endif()
