# NLP conformance: every nlp_solver plugin found on the plugin path runs the same problems.
# Select one with ROMOPT_CONFORMANCE_PLUGIN=<name or path/to/plugin.so> (and optionally
# ROMOPT_CONFORMANCE_OPTIONS='<json>'), or pass --plugin=<name or path> [--options=<json>].
add_library(romopt_nlp_test_problems STATIC nlp_test_problems.cpp)
target_link_libraries(romopt_nlp_test_problems PUBLIC romopt::core PRIVATE romopt_warnings)
target_include_directories(romopt_nlp_test_problems PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

romopt_add_test(NAME test_nlp_test_problems SOURCES nlp_test_problems_test.cpp
  LIBS romopt_nlp_test_problems LABELS optim nlp)
romopt_add_test(NAME test_nlp_conformance SOURCES nlp_conformance_test.cpp
  LIBS romopt_nlp_test_problems LABELS optim nlp conformance)
# The plugins under test must be built first.
foreach(p romopt_plugin_ipopt romopt_plugin_nlopt romopt_plugin_sqp)
  if(TARGET ${p})
    add_dependencies(test_nlp_conformance ${p})
  endif()
endforeach()
