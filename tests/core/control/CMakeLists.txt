# The ROM MPC planner and the walking FSM. Loads the ipopt plugin: build romopt_plugin_ipopt.
romopt_add_test(NAME test_control_planner SOURCES walking_fsm_test.cpp rom_planner_test.cpp LABELS control)
