strata_add_test(test_marginalization test_marginalization.cpp)
strata_add_test(test_fixed_lag_smoother test_fixed_lag_smoother.cpp)
if(TARGET strata_frontends_datasets)  # the pose-graph replay driver
  strata_add_test(test_incremental_smoother test_incremental_smoother.cpp LIBS strata_frontends_datasets)
endif()
