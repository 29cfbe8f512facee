romopt_add_test(NAME test_executor_processes SOURCES processes_executor_test.cpp processes_study_test.cpp LABELS exec modelopt)
add_dependencies(test_executor_processes romopt)
foreach(p romopt_plugin_serial romopt_plugin_processes romopt_plugin_five_link romopt_plugin_ipopt
         romopt_plugin_composite romopt_plugin_monomial romopt_plugin_lip_dynamics)
  if(TARGET ${p})
    add_dependencies(test_executor_processes ${p})
  endif()
endforeach()
