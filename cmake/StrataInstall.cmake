# Install rules and the exported CMake package: find_package(Strata REQUIRED) gives strata::core,
# strata::factors and every frontend that was built (strata::frontends_datasets, _imu, _lidar,
# _camera, … and strata::frontends for all of them), with the packages they need found for the user.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(_frontends GLOBAL PROPERTY STRATA_EXPORTED_FRONTENDS)
get_property(_frontend_includes GLOBAL PROPERTY STRATA_FRONTEND_INCLUDE_DIRS)
get_property(_packages GLOBAL PROPERTY STRATA_PACKAGE_DEPENDENCIES)
if(_packages)
  list(REMOVE_DUPLICATES _packages)
endif()
set(_targets strata_core strata_factors)
if(_frontends)
  list(APPEND _targets ${_frontends} strata_frontends)
endif()

install(TARGETS ${_targets} EXPORT StrataTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/ factors/include/ ${_frontend_includes} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT StrataTargets NAMESPACE strata:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Strata)
install(FILES cmake/FindStrataCHOLMOD.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Strata)

# Written into StrataConfig.cmake: one find_dependency() per package a frontend needs.
set(STRATA_FIND_DEPENDENCIES "")
foreach(p ${_packages})
  string(APPEND STRATA_FIND_DEPENDENCIES "find_dependency(${p})\n")
endforeach()
configure_package_config_file(cmake/StrataConfig.cmake.in ${CMAKE_BINARY_DIR}/StrataConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Strata)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/StrataConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/StrataConfig.cmake ${CMAKE_BINARY_DIR}/StrataConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Strata)
