# strata::factors — measurement models on core variables. Every source in src/ belongs to it.
file(GLOB STRATA_FACTORS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_factors ${STRATA_FACTORS_SOURCES})
add_library(strata::factors ALIAS strata_factors)
set_target_properties(strata_factors PROPERTIES EXPORT_NAME factors OUTPUT_NAME strata_factors)
target_include_directories(strata_factors PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_factors PUBLIC strata::core)
strata_set_warnings(strata_factors)
