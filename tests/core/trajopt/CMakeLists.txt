romopt_add_test(NAME test_trajopt SOURCES configuration_map_test.cpp walking_problem_test.cpp walking_hessian_test.cpp task_test.cpp lip_rom_test.cpp LABELS trajopt)
