# Benchmarks: always side by side with the reference implementation (Ceres, PCL) in one run,
# printing the ratio. Each area adds its benchmarks in benchmarks/<area>.cmake.
find_package(benchmark REQUIRED)
find_package(Ceres REQUIRED)

# The programs' conventions (CLI11 arguments, --help, --json, "error: …" and exit code 2) come
# from the examples' support library.
if(NOT TARGET strata_example_support)
  message(FATAL_ERROR "the benchmarks need STRATA_BUILD_EXAMPLES=ON (examples/support: command line and JSON)")
endif()

# strata_add_benchmark(name sources... [LIBS libs...]): built to build/bin/.
function(strata_add_benchmark name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE strata_example_support ${B_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  strata_set_warnings(${name})
endfunction()

file(GLOB _parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${_parts})
  include(${f})
endforeach()
