# libFuzzer targets, one per reader (STRATA_FUZZ=ON, clang only). Each writes the input to a
# scratch file, calls the reader through its public API and treats strata::InputError as a clean
# refusal; a crash, a sanitizer report, another exception or an accepted NaN is a finding
# (fuzz_support.hpp). scripts/fuzz.sh builds the seeds and runs them; .ci/run runs each for 30 s.
# The libraries are instrumented with -fsanitize=fuzzer-no-link (StrataOptions.cmake), so the
# same build also runs the test suite under ASan + UBSan.

# strata_add_fuzzer(name source LIBS libs... [DEFINES defs...])
function(strata_add_fuzzer name source)
  cmake_parse_arguments(F "" "" "LIBS;DEFINES" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_definitions(${name} PRIVATE ${F_DEFINES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  strata_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set_property(GLOBAL APPEND PROPERTY STRATA_FUZZERS ${name})
endfunction()

strata_add_fuzzer(fuzz_pose_graph fuzz_pose_graph.cpp LIBS strata::factors)
strata_add_fuzzer(fuzz_bal fuzz_bal.cpp LIBS strata::factors)
if(TARGET strata_frontends_datasets)
  set(_ds strata_frontends_datasets)
  strata_add_fuzzer(fuzz_euroc_imu fuzz_euroc_csv.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_EUROC_KIND=0)
  strata_add_fuzzer(fuzz_euroc_camera fuzz_euroc_csv.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_EUROC_KIND=1)
  strata_add_fuzzer(fuzz_euroc_lidar fuzz_euroc_csv.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_EUROC_KIND=2)
  strata_add_fuzzer(fuzz_ground_truth fuzz_euroc_csv.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_EUROC_KIND=3)
  strata_add_fuzzer(fuzz_sensor_yaml fuzz_sensor_yaml.cpp LIBS ${_ds})
  strata_add_fuzzer(fuzz_sim_config fuzz_sim_config.cpp LIBS ${_ds})
  strata_add_fuzzer(fuzz_pcd fuzz_scan.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_SCAN_EXT="pcd")
  strata_add_fuzzer(fuzz_ply fuzz_scan.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_SCAN_EXT="ply")
  strata_add_fuzzer(fuzz_kitti_bin fuzz_scan.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_SCAN_EXT="bin")
  strata_add_fuzzer(fuzz_tum fuzz_trajectory.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_TRAJECTORY_KITTI=0)
  strata_add_fuzzer(fuzz_kitti_poses fuzz_trajectory.cpp LIBS ${_ds} DEFINES STRATA_FUZZ_TRAJECTORY_KITTI=1)
endif()
if(TARGET strata_frontends_camera)
  strata_add_fuzzer(fuzz_eqvio_tracks fuzz_eqvio_tracks.cpp LIBS strata_frontends_camera)
endif()
if(TARGET strata_frontends_fusion)
  strata_add_fuzzer(fuzz_estimator_config fuzz_estimator_config.cpp LIBS strata_frontends_fusion)
endif()

get_property(_fuzzers GLOBAL PROPERTY STRATA_FUZZERS)
add_custom_target(fuzzers DEPENDS ${_fuzzers})
