if(TARGET strata_frontends_lidar)
  find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree features filters registration)
  strata_add_benchmark(bench_lidar lidar/bench_lidar.cpp LIBS strata_frontends_lidar benchmark::benchmark ${PCL_LIBRARIES})
  target_include_directories(bench_lidar SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_include_directories(bench_lidar PRIVATE ${PROJECT_SOURCE_DIR}/tests/lidar)
  target_compile_definitions(bench_lidar PRIVATE ${PCL_DEFINITIONS})
  # GCC 12 reports -Warray-bounds false positives inside Eigen code that PCL's registration
  # templates instantiate here (not in our code).
  target_compile_options(bench_lidar PRIVATE -Wno-array-bounds)
endif()
