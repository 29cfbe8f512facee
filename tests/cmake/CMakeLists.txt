# ROMOPT_REQUIRE_ALL (CI) makes a missing optional dependency a configure error: configures this
# source tree into throwaway folders with one dependency made missing (MuJoCo at a wrong path, DART
# disabled, three.js and Chromium at wrong paths) and checks that the configure fails with
# ROMOPT_REQUIRE_ALL=ON, naming what is missing and its Debian package, and passes without the
# option (about 30 s on 2 cores).
add_test(NAME cmake_require_all
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/require_all_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND})
set_tests_properties(cmake_require_all PROPERTIES LABELS "cmake" TIMEOUT 120)

# The run-time half: ROMOPT_SKIP_MISSING skips without the option and fails with it.
romopt_add_test(NAME test_require_all SOURCES require_all_macro_test.cpp LABELS cmake)
