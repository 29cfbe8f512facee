# install: the CLI (cli/), romopt_core, public headers, the plugins and a CMake package config.
include(CMakePackageConfigHelpers)
install(TARGETS romopt_core EXPORT romoptTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# romopt_app (app/) beside romopt_core, where the CLI's RPATH finds it. It is neither exported nor
# are its headers installed: find_package(romopt) gives romopt::core only, so an out-of-tree plugin,
# like an in-tree one, sees core and never the application layer.
install(TARGETS romopt_app LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/romopt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(EXPORT romoptTargets NAMESPACE romopt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/romopt)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/romoptConfig.cmake.in
  ${PROJECT_BINARY_DIR}/romoptConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/romopt
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/romoptConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/romoptConfig.cmake ${PROJECT_BINARY_DIR}/romoptConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/RomoptPlugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/romopt)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scripts/plots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/romopt/plots
  FILES_MATCHING PATTERN "*.py")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/experiments/ DESTINATION ${CMAKE_INSTALL_DATADIR}/romopt/experiments
  FILES_MATCHING PATTERN "*.json")
