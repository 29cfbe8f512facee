# Bullet vs MuJoCo (both plugins needed):
#  * test_sim_cross: the same open-loop torques from the same standing state, 0.2 s (< 1 s);
#  * test_sim_cross_walking: closed-loop walking (rom_mpc + LIP, 0.5 m/s, 10 s) in both engines
#    through the simulate study (about 2 x 8 s of CPU; labelled slow).
if(TARGET romopt_plugin_bullet AND TARGET romopt_plugin_mujoco)
  romopt_add_test(NAME test_sim_cross SOURCES cross_sim_open_loop_test.cpp LABELS sims)
  target_include_directories(test_sim_cross PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  add_dependencies(test_sim_cross romopt_plugin_bullet romopt_plugin_mujoco romopt_plugin_cassie)
  romopt_add_test(NAME test_sim_cross_walking SOURCES cross_sim_walking_test.cpp LABELS sims slow)
  add_dependencies(test_sim_cross_walking romopt romopt_plugin_bullet romopt_plugin_mujoco romopt_plugin_cassie
    romopt_plugin_rom_mpc romopt_plugin_ipopt romopt_plugin_active_set_qp romopt_plugin_monomial
    romopt_plugin_lip_dynamics romopt_plugin_composite romopt_plugin_sqp)
endif()
