romopt_add_test(NAME test_control SOURCES swing_foot_spline_test.cpp gait_library_test.cpp LABELS control)
romopt_add_test(NAME test_control_osc SOURCES osc_output_test.cpp osc_closed_loop_test.cpp LABELS control)
if(TARGET romopt_plugin_bullet)
  target_compile_definitions(test_control_osc PRIVATE ROMOPT_HAVE_BULLET=1)
  add_dependencies(test_control_osc romopt_plugin_bullet)
endif()
add_dependencies(test_control_osc romopt_plugin_cassie romopt_plugin_five_link romopt_plugin_active_set_qp)
# The ROM MPC planner and the walking FSM. Loads the sqp (default) and ipopt plugins: build
# romopt_plugin_sqp and romopt_plugin_ipopt.
romopt_add_test(NAME test_control_planner SOURCES walking_fsm_test.cpp rom_planner_test.cpp rom_prediction_error_test.cpp
  LABELS control)
# The path follower (the track study's command source), with a kinematic unicycle.
romopt_add_test(NAME test_control_path SOURCES path_follower_test.cpp LABELS control)
