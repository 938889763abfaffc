# strata::core — math, variables, graph, solvers, smoother, degeneracy analysis, gate.
# Depends on Eigen and SuiteSparse only.
add_library(strata_core
  src/values.cpp
  src/noise_model.cpp
  src/factor_graph.cpp
  src/linear_system.cpp
  src/optimizer.cpp
)
add_library(strata::core ALIAS strata_core)
set_target_properties(strata_core PROPERTIES EXPORT_NAME core OUTPUT_NAME strata_core)
target_include_directories(strata_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_core PUBLIC Eigen3::Eigen PRIVATE SuiteSparse::CHOLMOD)
strata_set_warnings(strata_core)
