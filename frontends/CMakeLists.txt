# strata::frontends — sensor frontends (LiDAR, visual, IMU, datasets). OpenCV and PCL are allowed
# here and in examples/ only. Each subfolder adds its own library; strata::frontends collects them.
add_library(strata_frontends INTERFACE)
add_library(strata::frontends ALIAS strata_frontends)
target_link_libraries(strata_frontends INTERFACE strata::core strata::factors)
