romopt_add_test(NAME test_ipopt_plugin SOURCES ipopt_plugin_test.cpp
  LIBS romopt_nlp_test_problems LABELS optim nlp ipopt)
if(TARGET romopt_plugin_ipopt)
  add_dependencies(test_ipopt_plugin romopt_plugin_ipopt)
endif()
if(TARGET romopt_ipopt_block_ldl)
  romopt_add_test(NAME test_ipopt_block_ldl SOURCES kkt/block_ldl_test.cpp LIBS romopt_ipopt_block_ldl LABELS optim ipopt)
endif()
