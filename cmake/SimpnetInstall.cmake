# cmake --install: headers, libsimpnet_core, the URDFs and a package config for find_package(simpnet).
include(CMakePackageConfigHelpers)

install(TARGETS simpnet_core EXPORT simpnetTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY cpp/include/simpnet DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY python/simpnet/robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/simpnet/robots
        FILES_MATCHING PATTERN "*.urdf")
install(EXPORT simpnetTargets NAMESPACE simpnet::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/simpnet)

configure_package_config_file(cmake/simpnetConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/simpnetConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/simpnet)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/simpnetConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/simpnetConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/simpnetConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/simpnet)
