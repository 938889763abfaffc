# Example programs, built to build/bin/. Each takes --help and --json.
add_library(strata_example_support STATIC support/cli.cpp support/pose_graph_io.cpp)
target_include_directories(strata_example_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(strata_example_support PUBLIC strata::core strata::factors)
strata_set_warnings(strata_example_support)

add_executable(pose_graph pose_graph.cpp)
target_link_libraries(pose_graph PRIVATE strata_example_support)
strata_set_warnings(pose_graph)
