romopt_add_test(NAME test_qp_conformance SOURCES qp_conformance_test.cpp LABELS optim qp plugins)
target_include_directories(test_qp_conformance PRIVATE ${PROJECT_SOURCE_DIR}/tests/core/optim/qp_solver)
# The suite runs over the plugins found at run time; make sure ours is built first.
if(TARGET romopt_plugin_active_set_qp)
  add_dependencies(test_qp_conformance romopt_plugin_active_set_qp)
endif()
# The independent check against Ipopt needs the ipopt plugin's qp_solver.
if(TARGET romopt_plugin_ipopt)
  add_dependencies(test_qp_conformance romopt_plugin_ipopt)
endif()
