# Engine-specific checks of the mujoco simulator: its generated model against romopt's multibody
# (mass, CoM, M(q), bias forces, contact points, rods), a 10 s stand, MuJoCo errors as romopt
# errors. The simulator class is compiled in (the test reads MuJoCo's model and data).
if(TARGET romopt_plugin_mujoco)
  set(src ${PROJECT_SOURCE_DIR}/plugins/sims/mujoco)
  romopt_add_test(NAME test_sim_mujoco
    SOURCES mujoco_model_test.cpp ${src}/mujoco_simulator.cpp ${src}/mujoco_mjcf.cpp
    LIBS romopt_mujoco_lib LABELS sims)
  target_include_directories(test_sim_mujoco PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${src})
  add_dependencies(test_sim_mujoco romopt_plugin_mujoco romopt_plugin_cassie romopt_plugin_five_link)
endif()
