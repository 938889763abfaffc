# Dataset tools: trajectory evaluation and the SubT-like simulator.
if(TARGET strata_frontends_datasets)
  strata_add_example(evaluate_trajectory datasets/evaluate_trajectory.cpp LIBS strata_frontends_datasets)
  strata_add_example(simulate datasets/simulate.cpp LIBS strata_frontends_datasets)
endif()
