romopt_add_test(NAME test_trajopt_study SOURCES trajopt_study_test.cpp LIBS romopt::app LABELS trajopt)
add_dependencies(test_trajopt_study romopt)
romopt_add_test(NAME test_model_optimization_study SOURCES model_optimization_study_test.cpp checkpoint_fingerprint_test.cpp
  LIBS romopt::app LABELS modelopt)
add_dependencies(test_model_optimization_study romopt)
romopt_add_test(NAME test_simulate_study SOURCES simulate_study_test.cpp LIBS romopt::app LABELS control)
add_dependencies(test_simulate_study romopt romopt_plugin_cassie romopt_plugin_osc_balance romopt_plugin_active_set_qp)
if(TARGET romopt_plugin_bullet)
  add_dependencies(test_simulate_study romopt_plugin_bullet)
  target_compile_definitions(test_simulate_study PRIVATE ROMOPT_HAVE_BULLET=1)
endif()
romopt_add_test(NAME test_cassie_examples SOURCES cassie_examples_test.cpp LIBS romopt::app LABELS modelopt)
add_dependencies(test_cassie_examples romopt)
# The track study (Cassie, Bullet, rom_mpc with the LIP): the quick course, ~10 s of simulation.
romopt_add_test(NAME test_track_study SOURCES track_study_test.cpp LIBS romopt::app LABELS control)
add_dependencies(test_track_study romopt romopt_plugin_cassie romopt_plugin_rom_mpc romopt_plugin_active_set_qp romopt_plugin_sqp
  romopt_plugin_ipopt romopt_plugin_composite romopt_plugin_monomial romopt_plugin_lip_dynamics)
if(TARGET romopt_plugin_bullet)
  add_dependencies(test_track_study romopt_plugin_bullet)
  target_compile_definitions(test_track_study PRIVATE ROMOPT_HAVE_BULLET=1)
endif()
romopt_add_test(NAME test_vector_field_study SOURCES vector_field_study_test.cpp LIBS romopt::app LABELS rom)
add_dependencies(test_vector_field_study romopt romopt_plugin_cassie romopt_plugin_five_link romopt_plugin_monomial romopt_plugin_lip_dynamics romopt_plugin_composite)
romopt_add_test(NAME test_compare_bases_study SOURCES compare_bases_study_test.cpp compare_bases_planner_test.cpp LIBS romopt::app LABELS modelopt)
add_dependencies(test_compare_bases_study romopt romopt_plugin_processes romopt_plugin_sqp romopt_plugin_active_set_qp romopt_plugin_five_link romopt_plugin_ipopt romopt_plugin_monomial romopt_plugin_trigonometric romopt_plugin_lip_dynamics romopt_plugin_composite)
romopt_add_test(NAME test_evaluate_study SOURCES evaluate_study_test.cpp LIBS romopt::app LABELS modelopt)
add_dependencies(test_evaluate_study romopt romopt_plugin_five_link romopt_plugin_ipopt romopt_plugin_processes romopt_plugin_serial
  romopt_plugin_monomial romopt_plugin_lip_dynamics romopt_plugin_composite)
if(TARGET romopt_plugin_bullet)
  add_dependencies(test_evaluate_study romopt_plugin_bullet romopt_plugin_cassie romopt_plugin_rom_mpc romopt_plugin_sqp romopt_plugin_active_set_qp)
  target_compile_definitions(test_evaluate_study PRIVATE ROMOPT_HAVE_BULLET=1)
endif()
# The gait_library study (Cassie, the LIP embedded, two strides).
romopt_add_test(NAME test_gait_library_study SOURCES gait_library_study_test.cpp LIBS romopt::app LABELS trajopt)
add_dependencies(test_gait_library_study romopt romopt_plugin_cassie romopt_plugin_ipopt romopt_plugin_monomial
  romopt_plugin_lip_dynamics romopt_plugin_composite)
# Model optimization's closed-loop validation (Cassie in MuJoCo under the general-ROM planner).
romopt_add_test(NAME test_model_optimization_closed_loop SOURCES model_optimization_closed_loop_test.cpp
  LIBS romopt::app LABELS "modelopt;control")
add_dependencies(test_model_optimization_closed_loop romopt romopt_plugin_cassie romopt_plugin_rom_mpc romopt_plugin_ipopt
  romopt_plugin_processes romopt_plugin_active_set_qp romopt_plugin_monomial romopt_plugin_lip_dynamics romopt_plugin_composite)
if(TARGET romopt_plugin_mujoco)
  add_dependencies(test_model_optimization_closed_loop romopt_plugin_mujoco)
  target_compile_definitions(test_model_optimization_closed_loop PRIVATE ROMOPT_HAVE_MUJOCO=1)
endif()
# An experiment's executor section, or the default (processes).
romopt_add_test(NAME test_create_executor SOURCES create_executor_test.cpp LIBS romopt::app LABELS exec)
foreach(p romopt_plugin_processes romopt_plugin_serial romopt_plugin_five_link romopt_plugin_ipopt)
  if(TARGET ${p})
    add_dependencies(test_create_executor ${p})
  endif()
endforeach()
# The push_recovery study (Cassie standing under osc_balance in Bullet, three pushes).
romopt_add_test(NAME test_push_recovery_study SOURCES push_recovery_study_test.cpp LIBS romopt::app LABELS control)
add_dependencies(test_push_recovery_study romopt romopt_plugin_cassie romopt_plugin_osc_balance romopt_plugin_active_set_qp)
if(TARGET romopt_plugin_bullet)
  add_dependencies(test_push_recovery_study romopt_plugin_bullet)
  target_compile_definitions(test_push_recovery_study PRIVATE ROMOPT_HAVE_BULLET=1)
endif()
