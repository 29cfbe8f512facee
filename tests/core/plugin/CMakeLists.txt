# Fixture plugins, each in its own folder under the build tree (never the real plugin folder).
# romopt_fixture_plugin(<target> <folder> <file name without .so> <source> [<compile options>...])
set(FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
function(romopt_fixture_plugin target subdir file source)
  add_library(${target} MODULE fixtures/${source})
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${file}
    LIBRARY_OUTPUT_DIRECTORY ${FIXTURE_DIR}/${subdir})
  target_link_libraries(${target} PRIVATE romopt::core)
  target_compile_options(${target} PRIVATE ${ARGN})
endfunction()
romopt_fixture_plugin(romopt_fixture_good good romopt_controller_fixture_good good_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_dup_a dup/a romopt_controller_fixture_dup duplicate_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_dup_b dup/b romopt_controller_fixture_dup duplicate_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_no_symbol no_symbol romopt_fixture_no_symbol no_symbol_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_wrong_api wrong_api romopt_controller_fixture_wrong_api
  wrong_api_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_throwing throwing romopt_controller_fixture_throwing
  throwing_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_wrong_interface wrong_interface
  romopt_controller_fixture_wrong_interface wrong_interface_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_unknown_kind unknown_kind romopt_gizmo_fixture_unknown_kind
  unknown_kind_plugin.cpp)
# A real build difference: Eigen's alignment differs from the host's (128 bytes, which no
# instruction set gives by default).
romopt_fixture_plugin(romopt_fixture_wrong_abi wrong_abi romopt_controller_fixture_wrong_abi
  wrong_abi_plugin.cpp -DEIGEN_MAX_ALIGN_BYTES=128 -DEIGEN_MAX_STATIC_ALIGN_BYTES=128)
# The good plugin in files whose names do not match its entry: another name, another kind.
romopt_fixture_plugin(romopt_fixture_renamed renamed romopt_controller_fixture_renamed
  good_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_wrong_kind_file wrong_kind_file romopt_basis_fixture_good
  good_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_mislabelled mislabelled romopt_basis_fixture_mislabelled
  mislabelled_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_bad_default bad_default romopt_controller_fixture_bad_default
  bad_default_plugin.cpp)

romopt_add_test(NAME test_plugin_registry SOURCES registry_test.cpp options_test.cpp LABELS core)
get_property(romopt_plugin_targets GLOBAL PROPERTY ROMOPT_PLUGIN_TARGETS)
target_compile_definitions(test_plugin_registry PRIVATE ROMOPT_FIXTURE_DIR="${FIXTURE_DIR}")
add_dependencies(test_plugin_registry romopt_fixture_good romopt_fixture_dup_a romopt_fixture_dup_b
  romopt_fixture_no_symbol romopt_fixture_wrong_api romopt_fixture_throwing
  romopt_fixture_wrong_interface romopt_fixture_unknown_kind romopt_fixture_wrong_abi
  romopt_fixture_renamed romopt_fixture_wrong_kind_file romopt_fixture_mislabelled
  romopt_fixture_bad_default
  ${romopt_plugin_targets})
