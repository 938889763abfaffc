# strata::frontends_fusion — the IMU-centric estimator (issue 21): states X V B at the measurement
# times, IMU and bias random-walk factors between them, on the fixed-lag smoother; sources push
# measurements through the FactorGate (LiDAR today). YAML configuration through yaml-cpp.
find_package(yaml-cpp REQUIRED)
file(GLOB STRATA_FUSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_frontends_fusion ${STRATA_FUSION_SOURCES})
add_library(strata::frontends_fusion ALIAS strata_frontends_fusion)
target_include_directories(strata_frontends_fusion PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_frontends_fusion PUBLIC strata::core strata::factors strata_frontends_datasets
  strata_frontends_lidar strata_frontends_visual
  strata_frontends_camera PRIVATE yaml-cpp)
target_compile_definitions(strata_frontends_fusion PRIVATE
  STRATA_VLIO_DEFAULT_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/config/vlio_default.yaml")
strata_set_warnings(strata_frontends_fusion)
target_link_libraries(strata_frontends INTERFACE strata_frontends_fusion)
strata_export_frontend(strata_frontends_fusion PACKAGES "yaml-cpp")
install(FILES config/vlio_default.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/strata)
