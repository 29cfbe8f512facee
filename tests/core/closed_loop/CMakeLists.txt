romopt_add_test(NAME test_closed_loop SOURCES simulate_test.cpp proxy_test.cpp sensors_test.cpp estimator_test.cpp LABELS "sim;control")
add_dependencies(test_closed_loop romopt_plugin_five_link romopt_plugin_cassie)
