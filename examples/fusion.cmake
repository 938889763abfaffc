# The IMU-centric estimator on EuRoC-layout datasets.
if(TARGET strata_frontends_fusion)
  strata_add_example(vlio_run fusion/vlio_run.cpp LIBS strata_frontends_fusion)
endif()
if(TARGET strata_frontends_fusion)
  strata_add_example(gate_confusion fusion/gate_confusion.cpp LIBS strata_frontends_fusion)
endif()
# One SVG of vlio_run output folders (the demo's picture); run_outputs reads those folders.
if(TARGET strata_frontends_datasets)
  strata_add_example(plot_runs fusion/plot_runs.cpp fusion/run_outputs.cpp LIBS strata_frontends_datasets)
endif()
if(TARGET strata_frontends_fusion)
  strata_add_example(vio_tracks fusion/vio_tracks.cpp LIBS strata_frontends_fusion)
endif()
