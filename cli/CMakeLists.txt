# The `romopt` command-line program. One file per subcommand (cmd_<name>.cpp), dispatched from main.cpp.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(romopt ${cli_sources})
target_link_libraries(romopt PRIVATE romopt::app romopt::core romopt_warnings)
target_compile_definitions(romopt PRIVATE ROMOPT_VERSION="${PROJECT_VERSION}")
set_target_properties(romopt PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS romopt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
