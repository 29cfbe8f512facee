romopt_add_test(NAME test_cli SOURCES cli_test.cpp LABELS cli)
target_compile_definitions(test_cli PRIVATE
  ROMOPT_FIXTURE_DIR="${CMAKE_BINARY_DIR}/tests/core/plugin/fixtures")
add_dependencies(test_cli romopt romopt_fixture_good)
