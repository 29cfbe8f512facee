# control: controllers' building blocks — the operational-space QP controller and its outputs,
# walking commands, the ROM MPC planner (rom_planner*, paper §VII-A), the walking FSM, and the
# swing-foot spline (shared with the trajectory optimization), the ROM's gait library.
target_sources(romopt_core PRIVATE osc_output.cpp operational_space_controller.cpp walking_command.cpp
  rom_planner.cpp rom_planner_problem.cpp walking_fsm.cpp swing_foot_spline.cpp lip_walk.cpp
  path_follower.cpp rom_prediction_error.cpp gait_library.cpp)
