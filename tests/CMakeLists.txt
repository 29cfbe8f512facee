# Tests mirror the source tree: tests/core/<area>/, tests/plugins/<kind>/, tests/cli/.
# romopt_add_test(NAME <name> SOURCES <files...> [LIBS <targets...>] [LABELS <labels...>])
# The tests are compiled with ROMOPT_REQUIRE_ALL=0/1 (the CMake option) and see tests/support/
# (romopt_require.h: ROMOPT_SKIP_MISSING).
function(romopt_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE romopt::core romopt_warnings GTest::gtest GTest::gtest_main ${T_LIBS})
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${T_NAME} PRIVATE
    ROMOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROMOPT_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ROMOPT_BUILD_PLUGIN_DIR="${ROMOPT_BUILD_PLUGIN_DIR}"
    ROMOPT_CLI="$<TARGET_FILE:romopt>"
    ROMOPT_REQUIRE_ALL=$<BOOL:${ROMOPT_REQUIRE_ALL}>)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

# Every folder below tests/ with a CMakeLists.txt is added (so such a file must not add its
# own subfolders).
file(GLOB_RECURSE test_lists LIST_DIRECTORIES false ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT test_lists)
foreach(lst IN LISTS test_lists)
  get_filename_component(dir ${lst} DIRECTORY)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${dir})
  add_subdirectory(${dir} ${CMAKE_CURRENT_BINARY_DIR}/${rel})
endforeach()
