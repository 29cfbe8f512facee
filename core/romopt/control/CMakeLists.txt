# control: the ROM MPC planner (rom_planner*, paper §VII-A) and the walking finite-state machine.
target_sources(romopt_core PRIVATE rom_planner.cpp rom_planner_problem.cpp walking_fsm.cpp)
