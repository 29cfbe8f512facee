# trajopt: the walking trajectory optimization (DIRCON with the ROM embedded), tasks, the
# nominal-gait initial guess, the solution checks and gait libraries solved over a task grid.
target_sources(romopt_core PRIVATE
  configuration_map.cpp embedding_signals.cpp task.cpp walking_options.cpp
  walking_problem.cpp walking_blocks.cpp walking_hessian.cpp nominal_gait.cpp lip_rom.cpp walking_solution.cpp warm_start.cpp hybrid_planner_problem.cpp hybrid_planner.cpp rom_embedding_output.cpp
  gait_library.cpp)
