romopt_add_test(NAME test_experiment SOURCES experiment_test.cpp LIBS romopt::app LABELS core)
target_compile_definitions(test_experiment PRIVATE
  ROMOPT_FIXTURE_DIR="${CMAKE_BINARY_DIR}/tests/core/plugin/fixtures")
add_dependencies(test_experiment romopt_fixture_good)
