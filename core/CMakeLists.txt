# strata::core — math, variables, graph, solvers, smoother, degeneracy analysis, gate.
# Depends on Eigen and SuiteSparse only. Every source in src/ belongs to it.
file(GLOB STRATA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_core ${STRATA_CORE_SOURCES})
add_library(strata::core ALIAS strata_core)
set_target_properties(strata_core PROPERTIES EXPORT_NAME core OUTPUT_NAME strata_core)
target_include_directories(strata_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_core PUBLIC Eigen3::Eigen PRIVATE StrataDeps::CHOLMOD)
strata_set_warnings(strata_core)
