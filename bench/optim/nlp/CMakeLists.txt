# bench_nlp: Ipopt (and NLopt) median solve times on HS071 and a 5000-variable sparse problem.
set(tp ${PROJECT_SOURCE_DIR}/tests/plugins/solvers/nlp_conformance)
romopt_add_bench(NAME bench_nlp SOURCES bench_nlp.cpp ${tp}/nlp_test_problems.cpp)
target_include_directories(bench_nlp PRIVATE ${tp})
foreach(p romopt_plugin_ipopt romopt_plugin_nlopt)
  if(TARGET ${p})
    add_dependencies(bench_nlp ${p})
  endif()
endforeach()
