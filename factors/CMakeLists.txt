# strata::factors — measurement models on core variables.
add_library(strata_factors
  src/factors.cpp
)
add_library(strata::factors ALIAS strata_factors)
set_target_properties(strata_factors PROPERTIES EXPORT_NAME factors OUTPUT_NAME strata_factors)
target_include_directories(strata_factors PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_factors PUBLIC strata::core)
strata_set_warnings(strata_factors)
