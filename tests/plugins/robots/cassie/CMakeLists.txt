romopt_add_test(NAME test_robot_cassie SOURCES cassie_test.cpp LABELS robots)
target_include_directories(test_robot_cassie PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_dependencies(test_robot_cassie romopt_plugin_cassie)
