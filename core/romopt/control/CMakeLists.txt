# control: controllers' building blocks — the operational-space QP controller and its outputs,
# walking commands, the ROM MPC planner (rom_planner*, paper §VII-A) and the walking FSM.
target_sources(romopt_core PRIVATE osc_output.cpp operational_space_controller.cpp walking_command.cpp
  rom_planner.cpp rom_planner_problem.cpp walking_fsm.cpp)
