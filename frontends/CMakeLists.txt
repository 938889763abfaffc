# strata::frontends — sensor frontends, each in namespace strata::<folder>. OpenCV and PCL are
# allowed here and in examples/ only.
# Each subfolder (datasets/, imu/, lidar/, visual/, fusion/) adds its own library target
# strata_frontends_<name> and appends it to strata::frontends.
add_library(strata_frontends INTERFACE)
add_library(strata::frontends ALIAS strata_frontends)
target_link_libraries(strata_frontends INTERFACE strata::core strata::factors)
if(STRATA_BUILD_FRONTENDS)
  file(GLOB _subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
  foreach(d ${_subdirs})
    if(EXISTS ${d}/CMakeLists.txt)
      add_subdirectory(${d})
    endif()
  endforeach()
endif()
