# Test suite: Catch2 2.x; every TEST_CASE is registered with ctest. Each area's folder has its own
# CMakeLists.txt calling strata_add_test.
find_package(Catch2 REQUIRED)
include(Catch)

# In the Sanitize build (CI's lean ASan + UBSan build, scripts/ci_sanitize.sh) the test files are
# built with ASan alone: UBSan's checks on Catch2's expanded assertions cost ~30 % of each test
# file's compile time, and the code under test is the libraries', which keep both sanitizers. Inline
# library code instantiated only in a test goes without UBSan there; RelWithDebInfo with
# STRATA_SANITIZE=ON keeps both everywhere.
if(STRATA_SANITIZE)
  add_compile_options($<$<CONFIG:Sanitize>:-fno-sanitize=undefined>)
endif()

add_library(strata_test_main STATIC support/catch_main.cpp)
target_link_libraries(strata_test_main PUBLIC Catch2::Catch2 strata::core strata::factors nlohmann_json::nlohmann_json)
target_include_directories(strata_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(strata_test_main PUBLIC STRATA_DATA_DIR="${STRATA_DATA_DIR}"
  STRATA_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# strata_add_test(name sources... [LIBS libs...] [LABELS labels...]): a test executable whose
# TEST_CASEs become ctest tests named "<name>:<case>". A case that needs missing shared data prints
# the skip message of support/test_data.hpp, which ctest reports as skipped. Label
# sanitizer_slow: left out of the ASan + UBSan run in .ci/run (ctest -LE sanitizer_slow), still run
# by the Release suite; LABELS gives it to every case of the executable, the Catch2 tag
# [sanitizer_slow] on a TEST_CASE to that case only. Tagged: the cases over about 1.2 s in the
# quiet Release suite (simulated flights of seconds, the large replays), which take 0.5-15 min each
# under ASan + UBSan (20-40x); shorter cases go through the same code (the estimator's sources, the
# gate, the readers, every program's bad input), so the sanitizer run keeps them all.
function(strata_add_test name)
  cmake_parse_arguments(T "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE strata_test_main ${T_LIBS})
  strata_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set(_properties SKIP_REGULAR_EXPRESSION "SKIPPED: shared data file not found")
  if(T_LABELS)
    list(APPEND _properties LABELS "${T_LABELS}")
  endif()
  set(_tagged "")
  foreach(src ${T_UNPARSED_ARGUMENTS})
    get_filename_component(src ${src} ABSOLUTE)
    file(STRINGS ${src} _hits REGEX "\\[sanitizer_slow\\]")
    list(APPEND _tagged ${_hits})
  endforeach()
  if(NOT _tagged)
    catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES ${_properties})
    return()
  endif()
  # Two discoveries: the untagged cases as usual (a spec of exclusions alone would list the hidden
  # [.] cases too, hence ~[.]), the tagged ones with the label added.
  catch_discover_tests(${name} TEST_PREFIX "${name}:" TEST_SPEC "~[sanitizer_slow]~[.]" PROPERTIES ${_properties})
  set(_slow_labels ${T_LABELS} sanitizer_slow)
  catch_discover_tests(${name} TEST_PREFIX "${name}:" TEST_SPEC "[sanitizer_slow]"
    PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: shared data file not found" LABELS "${_slow_labels}")
endfunction()

file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${_areas})
  if(EXISTS ${d}/CMakeLists.txt AND NOT d MATCHES "install_consumer$")
    add_subdirectory(${d})
  endif()
endforeach()
