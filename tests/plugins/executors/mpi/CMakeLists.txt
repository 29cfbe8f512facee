# Runs `mpirun -n 2 romopt run` on the quick five-link experiment; needs OpenMPI's mpirun.
if(TARGET romopt_plugin_mpi AND MPIEXEC_EXECUTABLE)
  romopt_add_test(NAME test_executor_mpi SOURCES mpi_study_test.cpp LABELS exec modelopt mpi)
  target_compile_definitions(test_executor_mpi PRIVATE ROMOPT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_executor_mpi romopt romopt_plugin_mpi romopt_plugin_serial)
  foreach(p romopt_plugin_five_link romopt_plugin_ipopt romopt_plugin_composite romopt_plugin_monomial
           romopt_plugin_lip_dynamics)
    if(TARGET ${p})
      add_dependencies(test_executor_mpi ${p})
    endif()
  endforeach()
endif()
