romopt_add_test(NAME test_exec SOURCES executor_test.cpp LABELS exec)
