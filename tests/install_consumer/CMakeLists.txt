# A user project built against an installed Strata: find_package + link, nothing else. It uses the
# core and factors, a dataset reader, the simulator, the LiDAR and the visual frontends.
cmake_minimum_required(VERSION 3.16)
# C as well as C++: PCL's package configuration (found for strata::frontends_datasets) needs it.
project(strata_consumer C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Strata REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE strata::core strata::factors strata::frontends_datasets
  strata::frontends_lidar strata::frontends_visual)
