# control: controllers' building blocks (the operational-space QP controller and its outputs) and
# the swing-foot spline shared with the trajectory optimization.
target_sources(romopt_core PRIVATE osc_output.cpp operational_space_controller.cpp walking_command.cpp swing_foot_spline.cpp)
