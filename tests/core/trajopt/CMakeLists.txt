romopt_add_test(NAME test_trajopt SOURCES configuration_map_test.cpp walking_problem_test.cpp walking_hessian_test.cpp walking_threads_test.cpp task_test.cpp lip_rom_test.cpp warm_start_test.cpp hybrid_planner_problem_test.cpp LABELS trajopt)
romopt_add_test(NAME test_hybrid_planner SOURCES hybrid_planner_test.cpp LIBS romopt::app LABELS trajopt)
