# Installs the toolkit into a temporary prefix, builds examples/plugins/projected_gradient against
# it with find_package(romopt), and loads the result from an experiment with the installed CLI.
add_test(NAME out_of_tree_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(out_of_tree_plugin PROPERTIES LABELS "install" TIMEOUT 120)
