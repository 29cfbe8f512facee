# Conformance suite over every simulator plugin (and every robot): what any Simulator must do.
# A new simulator plugin (e.g. MuJoCo) adds its name to kSimulators in the test and a dependency
# below.
romopt_add_test(NAME test_sim_conformance SOURCES sim_conformance_test.cpp sim_course_test.cpp LABELS sims)
target_include_directories(test_sim_conformance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_dependencies(test_sim_conformance romopt_plugin_cassie romopt_plugin_five_link)
if(TARGET romopt_plugin_bullet)
  add_dependencies(test_sim_conformance romopt_plugin_bullet)
endif()
if(TARGET romopt_plugin_mujoco)
  add_dependencies(test_sim_conformance romopt_plugin_mujoco)
endif()
