# romopt_add_plugin(NAME <name> KIND <kind> SOURCES <files...> [LIBS <targets...>])
# Builds one plugin as a MODULE library `romopt_<kind>_<name>.so`. Only the entry symbol is
# exported (-fvisibility=hidden). Works in the romopt tree and, through find_package(romopt),
# in an out-of-tree project:
#   in-tree:     output in <build>/lib/romopt/plugins, installed to <prefix>/lib/romopt/plugins
#   out-of-tree: output in the caller's binary dir, installed to <its prefix>/lib/romopt/plugins;
#                point ROMOPT_PLUGIN_PATH at the folder (or name the .so in the experiment).
include(GNUInstallDirs)
function(romopt_add_plugin)
  cmake_parse_arguments(P "" "NAME;KIND" "SOURCES;LIBS" ${ARGN})
  if(NOT P_NAME OR NOT P_KIND OR NOT P_SOURCES)
    message(FATAL_ERROR "romopt_add_plugin: NAME, KIND and SOURCES are required")
  endif()
  set(target romopt_plugin_${P_NAME})
  add_library(${target} MODULE ${P_SOURCES})
  if(DEFINED ROMOPT_BUILD_PLUGIN_DIR)
    set(out_dir ${ROMOPT_BUILD_PLUGIN_DIR})
  else()
    set(out_dir ${CMAKE_CURRENT_BINARY_DIR})
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "romopt_${P_KIND}_${P_NAME}"
    LIBRARY_OUTPUT_DIRECTORY ${out_dir}
    CXX_STANDARD 20
    CXX_STANDARD_REQUIRED ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    INSTALL_RPATH "$ORIGIN/../..")
  target_link_libraries(${target} PRIVATE romopt::core ${P_LIBS})
  if(TARGET romopt_warnings)
    target_link_libraries(${target} PRIVATE romopt_warnings)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra)
  endif()
  install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/romopt/plugins)
  set_property(GLOBAL APPEND PROPERTY ROMOPT_PLUGIN_TARGETS ${target})
endfunction()
