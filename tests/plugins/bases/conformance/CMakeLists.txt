romopt_add_test(NAME test_basis_conformance SOURCES basis_conformance_test.cpp LABELS bases)
target_include_directories(test_basis_conformance PRIVATE ${PROJECT_SOURCE_DIR}/tests/core/rom)
add_dependencies(test_basis_conformance romopt_plugin_monomial romopt_plugin_trigonometric
                 romopt_plugin_lip_dynamics romopt_plugin_composite)
