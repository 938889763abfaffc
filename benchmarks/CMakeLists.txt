# Benchmarks: always side by side with the reference implementation (Ceres, PCL) in one run,
# printing the ratio. Each area adds its benchmarks in benchmarks/<area>.cmake.
find_package(benchmark REQUIRED)
find_package(Ceres REQUIRED)

# strata_add_benchmark(name sources... [LIBS libs...]): built to build/bin/.
function(strata_add_benchmark name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE strata::core strata::factors ${B_LIBS})
  target_compile_definitions(${name} PRIVATE STRATA_DATA_DIR="${STRATA_DATA_DIR}")
  strata_set_warnings(${name})
endfunction()

file(GLOB _parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${_parts})
  include(${f})
endforeach()
