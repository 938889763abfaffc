# strata::frontends_datasets — the sensor data types (sensor_types.hpp) and one reader per format:
# EuRoC / ASL, OpenVINS ground truth, TUM, KITTI, sensor.yaml, LiDAR scans (.pcd / .ply through
# PCL, KITTI .bin); the simulator (SubT-like scenes), pose-graph files replayed as a stream,
# trajectory evaluation and time alignment.
# yaml-cpp for sensor.yaml, zlib for PNG, PCL in one translation unit (src/scan_io_pcl.cpp).
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
file(GLOB STRATA_DATASETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_frontends_datasets ${STRATA_DATASETS_SOURCES})
add_library(strata::frontends_datasets ALIAS strata_frontends_datasets)
target_include_directories(strata_frontends_datasets PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_frontends_datasets PUBLIC strata::core strata::factors PRIVATE yaml-cpp ZLIB::ZLIB)
target_include_directories(strata_frontends_datasets SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(strata_frontends_datasets PRIVATE ${PCL_LIBRARIES})
target_compile_definitions(strata_frontends_datasets PRIVATE ${PCL_DEFINITIONS}
  STRATA_SIM_DEFAULT_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/config/sim_default.yaml")
strata_set_warnings(strata_frontends_datasets)
target_link_libraries(strata_frontends INTERFACE strata_frontends_datasets)
strata_export_frontend(strata_frontends_datasets PACKAGES "yaml-cpp" "ZLIB" "PCL 1.10 COMPONENTS common io")
install(FILES config/sim_default.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/strata)
