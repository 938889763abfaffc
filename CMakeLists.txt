cmake_minimum_required(VERSION 3.16)
# C is enabled on purpose: find_package(PCL) fails inside VTK's MPI targets without it.
project(strata VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

include(StrataOptions)
# Before any target: their INSTALL_INTERFACE include paths use CMAKE_INSTALL_INCLUDEDIR.
include(GNUInstallDirs)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(StrataCHOLMOD REQUIRED)
# JSON output of the programs (examples, benchmarks) and its parsing in tests; not needed by the libraries.
find_package(nlohmann_json 3.10 REQUIRED)

# The shared real data sit beside the repository; tests and examples get the absolute path.
get_filename_component(STRATA_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" ABSOLUTE)

# libFuzzer's coverage feedback (STRATA_FUZZ) on the libraries only, not on tests and examples.
get_directory_property(_strata_compile_options COMPILE_OPTIONS)
if(STRATA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
add_subdirectory(core)
add_subdirectory(factors)
add_subdirectory(frontends)
set_directory_properties(PROPERTIES COMPILE_OPTIONS "${_strata_compile_options}")
if(STRATA_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(STRATA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(STRATA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STRATA_FUZZ)
  add_subdirectory(fuzz)
endif()

include(StrataInstall)
