if(NOT TARGET strata_frontends_datasets)
  return()  # a folder's own CMakeLists.txt: returns to tests/ only
endif()
strata_add_test(test_dataset_readers test_dataset_readers.cpp LIBS strata_frontends_datasets)
strata_add_test(test_repeated_stamps test_repeated_stamps.cpp LIBS strata_frontends_datasets)
strata_add_test(test_scan_io test_scan_io.cpp LIBS strata_frontends_datasets)
strata_add_test(test_trajectory_eval test_trajectory_eval.cpp LIBS strata_frontends_datasets)
strata_add_test(test_time_alignment test_time_alignment.cpp LIBS strata_frontends_datasets)
# OpenCV only to count Shi-Tomasi corners and decode the PNGs in the simulator test.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
strata_add_test(test_simulator test_simulator.cpp LIBS strata_frontends_datasets ${OpenCV_LIBS})
target_include_directories(test_simulator SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
strata_add_test(test_sim_null_space test_sim_null_space.cpp LIBS strata_frontends_datasets)
