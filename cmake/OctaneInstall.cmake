# Installs octane as a CMake package: find_package(octane) then link octane::octane.
include(CMakePackageConfigHelpers)

get_property(octane_libs GLOBAL PROPERTY OCTANE_LIBRARIES)
get_property(octane_include_dirs GLOBAL PROPERTY OCTANE_INCLUDE_DIRS)

# The plug-in hosts' whole-archive list (octane_enable_plugins): every static octane library.
set(OCTANE_PLUGIN_HOST_LIBRARIES "")
foreach(lib IN LISTS octane_libs)
  get_target_property(_type ${lib} TYPE)
  get_target_property(_export ${lib} EXPORT_NAME)
  if(_type STREQUAL "STATIC_LIBRARY")
    list(APPEND OCTANE_PLUGIN_HOST_LIBRARIES octane::${_export})
  endif()
endforeach()

install(TARGETS ${octane_libs} octane octane_plugin_api
  EXPORT octaneTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir IN LISTS octane_include_dirs)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT octaneTargets
  NAMESPACE octane::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/octane)

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/octaneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/octaneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/octane)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/octaneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_LIST_DIR}/OctanePlugin.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/octaneConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/octaneConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/octane)
