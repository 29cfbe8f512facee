# `romopt check-gradient` as a user runs it: bad input (exit 2 naming the option or JSON
# pointer), a solve that does not converge (exit 1), and a run on the quick five-link experiment.
romopt_add_test(NAME test_cli_check_gradient SOURCES check_gradient_cli_test.cpp LABELS cli modelopt)
add_dependencies(test_cli_check_gradient romopt)
