romopt_add_test(NAME test_robot_five_link SOURCES five_link_test.cpp LABELS robots)
target_include_directories(test_robot_five_link PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_dependencies(test_robot_five_link romopt_plugin_five_link)
