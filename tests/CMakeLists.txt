# Test suite: Catch2 2.x, one executable per area, every TEST_CASE registered with ctest.
find_package(Catch2 REQUIRED)
include(Catch)

add_library(strata_test_main STATIC support/catch_main.cpp)
target_link_libraries(strata_test_main PUBLIC Catch2::Catch2 strata::core strata::factors)
target_include_directories(strata_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(strata_test_main PUBLIC STRATA_DATA_DIR="${STRATA_DATA_DIR}"
  STRATA_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# strata_add_test(name sources... [LIBS libs...])
function(strata_add_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE strata_test_main ${T_LIBS})
  strata_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES SKIP_RETURN_CODE 4)
endfunction()

strata_add_test(test_lie_groups core/test_lie_groups.cpp)
strata_add_test(test_values core/test_values.cpp)
strata_add_test(test_noise_models core/test_noise_models.cpp)
strata_add_test(test_pose_factors factors/test_pose_factors.cpp)
strata_add_test(test_optimizer core/test_optimizer.cpp)
