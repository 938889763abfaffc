# strata_frontends_imu — IMU data for the IMU factors: EuRoC / OpenVINS csv readers, Kalibr-style
# sensor.yaml (yaml-cpp), and the 1 s prediction evaluation shared by tests and examples.
find_package(yaml-cpp REQUIRED)
add_library(strata_frontends_imu
  src/imu_csv.cpp
  src/imu_sensor_yaml.cpp
  src/imu_prediction_eval.cpp)
target_include_directories(strata_frontends_imu PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_frontends_imu PUBLIC strata::core strata::factors PRIVATE strata_frontends_datasets yaml-cpp)
strata_set_warnings(strata_frontends_imu)
target_link_libraries(strata_frontends INTERFACE strata_frontends_imu)
strata_export_frontend(strata_frontends_imu PACKAGES "yaml-cpp")
