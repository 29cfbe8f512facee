romopt_add_test(NAME test_controller_rom_mpc SOURCES rom_mpc_test.cpp LABELS control)
add_dependencies(test_controller_rom_mpc romopt_plugin_rom_mpc romopt_plugin_cassie romopt_plugin_five_link
  romopt_plugin_ipopt romopt_plugin_sqp romopt_plugin_active_set_qp romopt_plugin_monomial romopt_plugin_lip_dynamics romopt_plugin_composite)
if(TARGET romopt_plugin_bullet)
  # 6 × 10 s of walking (LIP and an optimized ROM: flat, turn, slope; about 6-15 s each on one core)
  # and a quick model optimization (about 25 s)
  romopt_add_test(NAME test_controller_rom_mpc_walking SOURCES rom_mpc_walking_test.cpp LABELS control)
  add_dependencies(test_controller_rom_mpc_walking romopt romopt_plugin_rom_mpc romopt_plugin_cassie romopt_plugin_bullet
    romopt_plugin_ipopt romopt_plugin_sqp romopt_plugin_active_set_qp romopt_plugin_monomial romopt_plugin_lip_dynamics romopt_plugin_composite
    romopt_plugin_processes romopt_plugin_serial)
endif()
if(TARGET romopt_plugin_mujoco)
  # The shipped uphill speed sweep (16 runs of 13 s in MuJoCo, about 40 s on 2 cores) and two 10 s
  # walks under the general-ROM planner (Example 1 and 5, about 15 s each).
  romopt_add_test(NAME test_controller_rom_mpc_claims SOURCES rom_mpc_claims_test.cpp LABELS control)
  add_dependencies(test_controller_rom_mpc_claims romopt romopt_plugin_rom_mpc romopt_plugin_cassie romopt_plugin_mujoco
    romopt_plugin_ipopt romopt_plugin_sqp romopt_plugin_active_set_qp romopt_plugin_monomial romopt_plugin_lip_dynamics
    romopt_plugin_composite romopt_plugin_processes)
endif()
