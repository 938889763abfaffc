# strata::frontends_camera (namespace strata::camera) — feature-track datasets and bundle adjustment
# over them (no OpenCV needed); ground truth comes from frontends/datasets.
add_library(strata_frontends_camera src/eqvio_tracks.cpp src/track_bundle_adjustment.cpp)
target_include_directories(strata_frontends_camera PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_frontends_camera PUBLIC strata::core strata::factors strata_frontends_datasets)
strata_set_warnings(strata_frontends_camera)
target_link_libraries(strata_frontends INTERFACE strata_frontends_camera)
strata_export_frontend(strata_frontends_camera)
