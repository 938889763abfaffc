# A user project built against an installed Strata: find_package + link, nothing else.
cmake_minimum_required(VERSION 3.16)
project(strata_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Strata REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE strata::core strata::factors)
