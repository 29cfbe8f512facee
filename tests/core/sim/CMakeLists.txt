romopt_add_test(NAME test_sim SOURCES simulator_base_test.cpp gait_analysis_test.cpp LABELS sim)
add_dependencies(test_sim romopt_plugin_five_link)
