# Example programs, built to build/bin/. Each takes --help and --json (one JSON object, last line).
# Shared helpers (argument errors, JSON output) live in support/; each area adds its programs in
# examples/<area>.cmake.
add_library(strata_example_support STATIC support/cli.cpp)
target_include_directories(strata_example_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(strata_example_support PUBLIC strata::core strata::factors nlohmann_json::nlohmann_json)
target_compile_definitions(strata_example_support PUBLIC STRATA_DATA_DIR="${STRATA_DATA_DIR}")
strata_set_warnings(strata_example_support)

# In the Sanitize build (CI's ASan + UBSan build) the programs' own files are built at -O0: they
# parse options and write output, and the templates of CLI11 and nlohmann-json make each of them
# 2.5x slower to compile at -O1 under the sanitizers, while the program tests run about as fast;
# the library code they run keeps the build type's -O1.
if(STRATA_SANITIZE)
  add_compile_options($<$<CONFIG:Sanitize>:-O0>)
endif()

# strata_add_example(name sources... [LIBS libs...])
function(strata_add_example name)
  cmake_parse_arguments(E "" "" "LIBS" ${ARGN})
  add_executable(${name} ${E_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE strata_example_support ${E_LIBS})
  strata_set_warnings(${name})
  set_property(GLOBAL APPEND PROPERTY STRATA_EXAMPLE_PROGRAMS ${name})  # tests/programs walks them all
endfunction()

file(GLOB _parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${_parts})
  include(${f})
endforeach()
