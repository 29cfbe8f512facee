romopt_add_test(NAME test_ipopt_plugin SOURCES ipopt_plugin_test.cpp
  LIBS romopt_nlp_test_problems LABELS optim nlp ipopt)
# the test's getrusage, which counts Ipopt's timing calls, must be the one the plugin's libipopt binds
target_link_options(test_ipopt_plugin PRIVATE -Wl,--export-dynamic-symbol=getrusage)
if(TARGET romopt_plugin_ipopt)
  add_dependencies(test_ipopt_plugin romopt_plugin_ipopt)
endif()
if(TARGET romopt_ipopt_block_ldl)
  romopt_add_test(NAME test_ipopt_block_ldl SOURCES kkt/block_ldl_test.cpp LIBS romopt_ipopt_block_ldl LABELS optim ipopt)
  # Again with the update product's baseline (SSE2) and AVX2 register tiles (the CPU's best
  # above); a CPU without AVX2 runs the baseline for both.
  foreach(kernel baseline avx2)
    gtest_discover_tests(test_ipopt_block_ldl TEST_SUFFIX .${kernel} DISCOVERY_TIMEOUT 60
      TEST_LIST test_ipopt_block_ldl_${kernel}_TESTS
      PROPERTIES ENVIRONMENT ROMOPT_KKT_KERNEL=${kernel} TIMEOUT ${ROMOPT_TEST_TIMEOUT})
    romopt_test_labels(test_ipopt_block_ldl_${kernel}_TESTS "optim;ipopt")
  endforeach()
endif()
if(TARGET romopt_ipopt_kkt)
  # (It links the block LDLT too, to compare the stand-in's factorizations with direct ones; the
# library's copy is hidden inside it.)
romopt_add_test(NAME test_ipopt_ma27_abi SOURCES kkt/ma27_abi_test.cpp LIBS ${CMAKE_DL_LIBS} romopt_ipopt_block_ldl
  LABELS optim ipopt)
  target_compile_definitions(test_ipopt_ma27_abi PRIVATE ROMOPT_IPOPT_KKT_LIB="$<TARGET_FILE:romopt_ipopt_kkt>")
  add_dependencies(test_ipopt_ma27_abi romopt_ipopt_kkt)
endif()
