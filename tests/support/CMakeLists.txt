# The test helpers' own tests. temp_dir_child is the program test_temp_dir runs (a gtest program
# that uses temp_dir.h as an environment variable says); it is not a test itself.
add_executable(temp_dir_child temp_dir_child.cpp)
target_link_libraries(temp_dir_child PRIVATE romopt_warnings GTest::gtest GTest::gtest_main)
target_include_directories(temp_dir_child PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
romopt_add_test(NAME test_temp_dir SOURCES temp_dir_test.cpp LABELS support)
target_compile_definitions(test_temp_dir PRIVATE ROMOPT_TEMP_DIR_CHILD="$<TARGET_FILE:temp_dir_child>")
add_dependencies(test_temp_dir temp_dir_child)
