# romopt_add_plugin(NAME <name> KIND <kind> SOURCES <files...> [LIBS <targets...>])
# Builds one plugin as a MODULE library `romopt_<kind>_<name>.so` into the build tree's plugin
# folder and installs it into the prefix's plugin folder. Only the entry symbol is exported.
function(romopt_add_plugin)
  cmake_parse_arguments(P "" "NAME;KIND" "SOURCES;LIBS" ${ARGN})
  set(target romopt_plugin_${P_NAME})
  add_library(${target} MODULE ${P_SOURCES})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "romopt_${P_KIND}_${P_NAME}"
    LIBRARY_OUTPUT_DIRECTORY ${ROMOPT_BUILD_PLUGIN_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    INSTALL_RPATH "$ORIGIN/../..")
  target_link_libraries(${target} PRIVATE romopt::core romopt_warnings ${P_LIBS})
  install(TARGETS ${target} LIBRARY DESTINATION ${ROMOPT_PLUGIN_INSTALL_DIR})
  set_property(GLOBAL APPEND PROPERTY ROMOPT_PLUGIN_TARGETS ${target})
endfunction()
