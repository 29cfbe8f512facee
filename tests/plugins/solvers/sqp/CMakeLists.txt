romopt_add_test(NAME test_sqp_plugin SOURCES sqp_plugin_test.cpp
  LIBS romopt_nlp_test_problems LABELS optim nlp sqp)
if(TARGET romopt_plugin_sqp)
  add_dependencies(test_sqp_plugin romopt_plugin_sqp)
endif()
