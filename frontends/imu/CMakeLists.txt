# strata_frontends_imu — the IMU-only prediction evaluation (issue 4) shared by tests and examples.
# IMU csv, ground truth and sensor.yaml are read by frontends/datasets.
add_library(strata_frontends_imu src/imu_prediction_eval.cpp)
target_include_directories(strata_frontends_imu PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_frontends_imu PUBLIC strata::core strata::factors strata_frontends_datasets)
strata_set_warnings(strata_frontends_imu)
target_link_libraries(strata_frontends INTERFACE strata_frontends_imu)
strata_export_frontend(strata_frontends_imu)
