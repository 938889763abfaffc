# strata::frontends_lidar — deskew, voxel downsampling, voxel-hash local map, scan-to-map
# point-to-plane registration with degeneracy-aware updates, LiDAR odometry. It consumes the
# datasets' LidarScan; the scan readers (and PCL) are in frontends/datasets.
file(GLOB STRATA_LIDAR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_frontends_lidar ${STRATA_LIDAR_SOURCES})
add_library(strata::frontends_lidar ALIAS strata_frontends_lidar)
target_include_directories(strata_frontends_lidar PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_frontends_lidar PUBLIC strata::core strata::factors strata_frontends_datasets)
strata_set_warnings(strata_frontends_lidar)
target_link_libraries(strata_frontends INTERFACE strata_frontends_lidar)
strata_export_frontend(strata_frontends_lidar)
