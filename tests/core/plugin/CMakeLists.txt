# Fixture plugins, each in its own folder under the build tree (never the real plugin folder).
set(FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
function(romopt_fixture_plugin name subdir source)
  add_library(${name} MODULE fixtures/${source})
  set_target_properties(${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY ${FIXTURE_DIR}/${subdir})
  target_link_libraries(${name} PRIVATE romopt::core)
endfunction()
romopt_fixture_plugin(romopt_fixture_good good good_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_dup_a dup duplicate_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_dup_b dup duplicate_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_no_symbol no_symbol no_symbol_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_wrong_api wrong_api wrong_api_plugin.cpp)
romopt_fixture_plugin(romopt_fixture_throwing throwing throwing_plugin.cpp)

romopt_add_test(NAME test_plugin_registry SOURCES registry_test.cpp options_test.cpp LABELS core)
target_compile_definitions(test_plugin_registry PRIVATE ROMOPT_FIXTURE_DIR="${FIXTURE_DIR}")
add_dependencies(test_plugin_registry romopt_fixture_good romopt_fixture_dup_a romopt_fixture_dup_b
  romopt_fixture_no_symbol romopt_fixture_wrong_api romopt_fixture_throwing)
