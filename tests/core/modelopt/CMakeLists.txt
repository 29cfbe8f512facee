romopt_add_test(NAME test_modelopt SOURCES envelope_gradient_test.cpp step_rule_test.cpp LABELS modelopt)
