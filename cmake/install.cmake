# Install rules and the CMake package: after `cmake --install <build> --prefix <p>`, an outside
# project's find_package(fdbench) gives fdb::core, fdb::nn and fdb::detector.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_fdb_install_targets)
foreach(_t core nn detector)
  if(TARGET fdb_${_t})
    set_target_properties(fdb_${_t} PROPERTIES EXPORT_NAME ${_t})
    list(APPEND _fdb_install_targets fdb_${_t})
    file(GLOB _hdrs ${PROJECT_SOURCE_DIR}/${_t}/*.h)
    install(FILES ${_hdrs} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${_t})
  endif()
endforeach()

install(TARGETS ${_fdb_install_targets} EXPORT fdbenchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT fdbenchTargets NAMESPACE fdb:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fdbench)

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/fdbenchConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/fdbenchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fdbench)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fdbenchConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fdbenchConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/fdbenchConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fdbench)
