romopt_add_test(NAME test_cli SOURCES cli_test.cpp resume_cli_test.cpp view_cli_test.cpp LABELS cli)
target_compile_definitions(test_cli PRIVATE
  ROMOPT_FIXTURE_DIR="${CMAKE_BINARY_DIR}/tests/core/plugin/fixtures")
# resume_cli_test.cpp runs the quick five-link model optimization
add_dependencies(test_cli romopt romopt_fixture_good romopt_fixture_wrong_abi romopt_fixture_throwing
  romopt_plugin_five_link romopt_plugin_ipopt romopt_plugin_serial
  romopt_plugin_composite romopt_plugin_monomial romopt_plugin_lip_dynamics)
# every shipped experiment, mutated: every plugin they name
romopt_add_test(NAME test_cli_mutations SOURCES mutation_test.cpp LIBS romopt::app LABELS cli)
get_property(romopt_plugin_targets GLOBAL PROPERTY ROMOPT_PLUGIN_TARGETS)
add_dependencies(test_cli_mutations romopt ${romopt_plugin_targets})
