# strata::frontends_visual — the camera frontend on OpenCV: camera model from a Kalibr / EuRoC
# calibration, brightness look-up table, KLT feature tracker with RANSAC on bearings, LiDAR depth
# for features, and per-frame visual health (failure detection).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video calib3d imgcodecs)
file(GLOB STRATA_VISUAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(strata_frontends_visual ${STRATA_VISUAL_SOURCES})
add_library(strata::frontends_visual ALIAS strata_frontends_visual)
target_include_directories(strata_frontends_visual PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_frontends_visual PUBLIC strata::core strata::factors strata_frontends_datasets
  ${OpenCV_LIBS})
strata_set_warnings(strata_frontends_visual)
target_link_libraries(strata_frontends INTERFACE strata_frontends_visual)
strata_export_frontend(strata_frontends_visual PACKAGES "OpenCV 4 COMPONENTS core imgproc video calib3d imgcodecs")
