# The benchmark programs' conventions and that both sides of a comparison solve the same problem.
if(TARGET bench_pose_graph AND TARGET bench_bundle_adjustment AND TARGET bench_imu AND TARGET make_synthetic_bal)
  strata_add_test(test_benchmark_programs test_benchmark_programs.cpp)
  add_dependencies(test_benchmark_programs bench_pose_graph bench_bundle_adjustment bench_imu make_synthetic_bal)
endif()
if(TARGET bench_long_run)
  strata_add_test(test_long_run_program test_long_run_program.cpp)
  add_dependencies(test_long_run_program bench_long_run)
endif()
