# scripts/check_layers.py: the layers (cli -> app -> core <- plugins) and the areas of core and
# app include one another only along the allowed graph (docs/ARCHITECTURE.md); and, so that the
# check cannot pass by checking nothing, its self-test: an upward include and includes against the
# layers injected into a copy of the tree, and a small tree with one of each violation, must fail
# with the file, line and edge named.
add_test(NAME check_layers COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
  --root ${PROJECT_SOURCE_DIR})
add_test(NAME check_layers_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
  --self-test)
set_tests_properties(check_layers check_layers_self_test PROPERTIES LABELS "layers" TIMEOUT 60)

# scripts/scaling_estimate.py on a result with known sample times (and one without them)
add_test(NAME scaling_estimate COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scaling_estimate_test.py)
set_tests_properties(scaling_estimate PROPERTIES LABELS "scripts" TIMEOUT 60)

# scripts/check_function_length.py: no function in core, app, plugins or cli over 150 lines but the
# listed ones, each within its ceiling; its self-test: made-up files with a long, a listed, a
# grown, a shortened and a missing function must be reported as such.
add_test(NAME check_function_length COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_function_length.py
  --root ${PROJECT_SOURCE_DIR})
add_test(NAME check_function_length_self_test COMMAND /usr/bin/python3
  ${PROJECT_SOURCE_DIR}/scripts/check_function_length.py --self-test)
set_tests_properties(check_function_length check_function_length_self_test PROPERTIES LABELS "layers" TIMEOUT 60)
