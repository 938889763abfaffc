# strata::frontends — sensor frontends, each in namespace strata::<folder>. OpenCV and PCL are
# allowed here and in examples/ only.
# Each subfolder (datasets/, imu/, lidar/, visual/, fusion/) adds its own library target
# strata_frontends_<name> and appends it to strata::frontends.
add_library(strata_frontends INTERFACE)
add_library(strata::frontends ALIAS strata_frontends)
set_target_properties(strata_frontends PROPERTIES EXPORT_NAME frontends)
target_link_libraries(strata_frontends INTERFACE strata::core strata::factors)

# strata_export_frontend(target [PACKAGES "pkg args" ...]): installs and exports `target` as
# strata::<target without the strata_ prefix> with its public headers (include/ of the calling
# folder); each PACKAGES entry is the find_package() call an installed Strata makes for the user
# (static libraries carry their private dependencies to the consumer's link).
function(strata_export_frontend target)
  cmake_parse_arguments(E "" "" "PACKAGES" ${ARGN})
  string(REGEX REPLACE "^strata_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  set_property(GLOBAL APPEND PROPERTY STRATA_EXPORTED_FRONTENDS ${target})
  set_property(GLOBAL APPEND PROPERTY STRATA_FRONTEND_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include/)
  set_property(GLOBAL APPEND PROPERTY STRATA_PACKAGE_DEPENDENCIES ${E_PACKAGES})
endfunction()
if(STRATA_BUILD_FRONTENDS)
  file(GLOB _subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
  foreach(d ${_subdirs})
    if(EXISTS ${d}/CMakeLists.txt)
      add_subdirectory(${d})
    endif()
  endforeach()
endif()
