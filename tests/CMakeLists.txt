# Tests mirror the source tree: tests/core/<area>/, tests/app/<area>/, tests/plugins/<kind>/, tests/cli/.
# A test of app/ (or one that calls it) links it with LIBS romopt::app.
# romopt_add_test(NAME <name> SOURCES <files...> [LIBS <targets...>] [LABELS <labels...>]
#                 [TIMEOUT <seconds>])
# Each gtest case becomes a ctest test with the LABELS and a TIMEOUT of <seconds> (default
# ROMOPT_TEST_TIMEOUT, 60 s: at least 5x every case measured under 12 s), so that a hung test
# fails instead of blocking CI; the cases measured slower get theirs, and the label "slow", from
# ROMOPT_TEST_TIMES below. The tests are compiled with ROMOPT_REQUIRE_ALL=0/1 (the CMake option)
# and see tests/support/ (romopt_require.h: ROMOPT_SKIP_MISSING; temp_dir.h: the per-process temp
# folders, removed when every test of the process passed; cli_runner.h: running the CLI).
# (A cache variable, so that a slower build, e.g. scripts/sanitize.sh's, can raise it.)
set(ROMOPT_TEST_TIMEOUT 60 CACHE STRING "default per-test timeout (s)")

# romopt_test_labels(<test list variable> <labels>): gives the gtest cases that a
# gtest_discover_tests(... TEST_LIST <variable>) call of this folder discovers their labels.
# gtest_discover_tests's PROPERTIES cannot carry a list (CMake 3.25 writes LABELS "a;b" as
# `LABELS a b`: the first label only, and the properties after it are lost), so the labels are set
# when ctest reads the folder's tests, by the script that tests/CMakeLists.txt writes below.
function(romopt_test_labels list_var labels)
  string(REPLACE ";" "," labels "${labels}")
  set_property(DIRECTORY APPEND PROPERTY ROMOPT_TEST_LISTS "${list_var}")
  set_property(DIRECTORY APPEND PROPERTY ROMOPT_TEST_LIST_LABELS "${labels}")
endfunction()

function(romopt_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT ${ROMOPT_TEST_TIMEOUT})
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE romopt::core romopt_warnings GTest::gtest GTest::gtest_main ${T_LIBS})
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${T_NAME} PRIVATE
    ROMOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROMOPT_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ROMOPT_BUILD_PLUGIN_DIR="${ROMOPT_BUILD_PLUGIN_DIR}"
    ROMOPT_CLI="$<TARGET_FILE:romopt>"
    ROMOPT_REQUIRE_ALL=$<BOOL:${ROMOPT_REQUIRE_ALL}>)
  set_target_properties(${T_NAME} PROPERTIES ROMOPT_TEST_LABELS "${T_LABELS}")
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 TEST_LIST ${T_NAME}_TESTS PROPERTIES TIMEOUT ${T_TIMEOUT})
  romopt_test_labels(${T_NAME}_TESTS "${T_LABELS}")
endfunction()

# The gtest cases slower than 12 s: <executable> <ctest test name> <seconds>, the larger of their
# times in `ctest -j1` and `ctest -j2` (as CI runs it) of a Release build on the 2-core Debian 12
# machine, 23 Dec 2026 (the whole suite: 257 s at -j1, 237 s at -j2). Their TIMEOUT is 4x that
# (at least ROMOPT_TEST_TIMEOUT); those over 20 s also get the label "slow" (`ctest -LE slow`
# leaves them out). A row that matches no test does nothing.
set(ROMOPT_TEST_TIMES
  # 16 uphill runs in MuJoCo through the processes executor: 52 s at -j1, 100 s at -j2
  test_controller_rom_mpc_claims
    RomMpcClaims.TheOptimalRomClimbsAPointTwoRadianSlopeFasterAndCheaperThanTheLip 100
  # 10 s of walking under the general planner, through the CLI: 15-18 s at -j1 under load
  test_controller_rom_mpc_claims RomMpcClaims.ATrainedEmbeddingWalksUnderTheGeneralPlanner 36
  test_controller_rom_mpc_claims RomMpcClaims.TheOptimalRomWalksUnderTheGeneralPlanner 32
  # 8 s up a slope at 2.6 m/s, twice (the ROM, the LIP): 47-48 s at -j2
  test_controller_rom_mpc_claims RomMpcClaims.TheOptimalRomClimbsAtTwoPointSixMetresPerSecondWhereTheLipFalls 60
  # 8 s at 1.0 m/s on flat ground, twice (without and with speed feedback): 14 CPU-s, 57 s wall at load 5
  test_controller_rom_mpc_claims RomMpcClaims.SpeedFeedbackMakesTheGeneralPlannerWalkTheCommandedSpeed 40
  # 20.5 s of the MuJoCo track, twice (the retry off, then cold)
  test_controller_rom_mpc_claims RomMpcClaims.AColdRetryPlansTheTracksWarmStartFailure 30
  # 6 s at 1.5 m/s on flat ground, twice (the first knot fixed, then soft): 12 s at -j1, quiet machine
  test_controller_rom_mpc_claims RomMpcClaims.ASoftFirstVelocityRemovesThePlannerFailuresAtTheContactRelease 40
  # a quick model optimization, then 10 s of walking: 11-13 s at -j1, 28-33 s at -j2
  test_controller_rom_mpc_walking RomMpcWalking.CassieTurnsWithAnOptimizedRom 33
  test_controller_rom_mpc_walking RomMpcWalking.CassieWalksWithAnOptimizedRom 30
  test_controller_rom_mpc_walking RomMpcWalking.CassieWalksUpTheSlopeWithAnOptimizedRom 28
  # three quick Cassie model optimizations (2, 1 and 1 more iterations), four closed-loop validations
  # in MuJoCo: 53 s at -j1 at load 3, 122 s at load 5
  test_model_optimization_closed_loop
    ModelOptimizationClosedLoop.ValidatesEveryIterateKeepsTheBestAndResumesExactly 65
  # 8 / 15 s, 8 / 14 s, 7 / 13 s
  test_trajopt WalkingHessianSolve.AnExactSolveThatCrawlsIsRetriedWithoutTheHessian 15
  test_cassie_examples "TableI/CassieExample.QuickVariantRuns/Example5  # GetParam() = 5" 14
  test_sim_cross_walking CrossSimWalking.CassieWalksAtHalfAMetrePerSecondInBulletAndInMujoco 13
  # headless Chromium, two launches per page (tests/core/viewer), at -j2 beside another build: 11-41 s
  test_viewer_browser ViewerBrowser.TrajoptPageDrawsTheSolvedStridesOfResultJson 13
  test_viewer_browser ViewerBrowser.SimulatePageDrawsTheWalkOfTrajectoryCsv 22
  test_viewer_browser ViewerBrowser.TrackPageDrawsThePathAndViewOverlaysTwoResults 41
  test_viewer_browser ViewerBrowser.ModelOptimizationPageDrawsTheLipAndTheOptimizedRom 24
  test_viewer_browser ViewerBrowser.EvaluateGaitPageDrawsEachRomsStride 21
  # four Cassie solves at 10 knots (the LIP and the Example 5 ROM on two slopes): 10 s alone, 18 s
  # beside a build
  test_evaluate_study EvaluateStudy.TheShippedExample5RomReproducesItsSlopeSavings 18
  # the same with the Example 1 ROM at two strides: 15 s beside two experiments
  test_evaluate_study EvaluateStudy.TheShippedExample1RomReproducesItsSavingsAtItsBoxCentre 15
  # 300 mutations of the shipped experiments, each checked twice, and 16 CLI calls: 19 s at -j1,
  # 45 s at -j2 beside the rest of the suite
  test_cli_mutations ValidateMutations.ValidateAndRunAgreeOnOneValueMutationsOfTheShippedExperiments 45
)
list(LENGTH ROMOPT_TEST_TIMES _n)
math(EXPR _rem "${_n} % 3")
if(NOT _rem EQUAL 0)
  message(FATAL_ERROR "ROMOPT_TEST_TIMES: rows of <executable> <test> <seconds>")
endif()

# Every folder below tests/ with a CMakeLists.txt is added (so such a file must not add its
# own subfolders). After it, the script that ctest runs once it has read the folder's discovered
# tests: their labels (romopt_test_labels), then the ROMOPT_TEST_TIMES rows of its executables.
file(GLOB_RECURSE test_lists LIST_DIRECTORIES false ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT test_lists)
foreach(lst IN LISTS test_lists)
  get_filename_component(dir ${lst} DIRECTORY)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${dir})
  add_subdirectory(${dir} ${CMAKE_CURRENT_BINARY_DIR}/${rel})

  get_property(_lists DIRECTORY ${dir} PROPERTY ROMOPT_TEST_LISTS)
  get_property(_list_labels DIRECTORY ${dir} PROPERTY ROMOPT_TEST_LIST_LABELS)
  if(NOT _lists)
    continue()
  endif()
  set(_script "# generated by tests/CMakeLists.txt: labels, and ROMOPT_TEST_TIMES\n")
  foreach(_var _labels IN ZIP_LISTS _lists _list_labels)
    string(REPLACE "," ";" _labels "${_labels}")
    string(APPEND _script "foreach(_romopt_test IN LISTS ${_var})\n"
      "  set_tests_properties(\"\${_romopt_test}\" PROPERTIES LABELS [==[${_labels}]==])\n"
      "endforeach()\n")
  endforeach()
  set(_i 0)
  while(_i LESS _n)
    math(EXPR _j "${_i} + 1")
    math(EXPR _k "${_i} + 2")
    list(GET ROMOPT_TEST_TIMES ${_i} _exe)
    list(GET ROMOPT_TEST_TIMES ${_j} _test)
    list(GET ROMOPT_TEST_TIMES ${_k} _seconds)
    math(EXPR _i "${_i} + 3")
    if(NOT TARGET ${_exe})  # not built in this configuration (a missing optional dependency)
      continue()
    endif()
    get_target_property(_srcdir ${_exe} SOURCE_DIR)
    if(NOT _srcdir STREQUAL dir)
      continue()
    endif()
    get_target_property(_labels ${_exe} ROMOPT_TEST_LABELS)
    if(NOT _labels)
      set(_labels "")
    endif()
    math(EXPR _timeout "4 * ${_seconds}")
    if(_timeout LESS ROMOPT_TEST_TIMEOUT)
      set(_timeout ${ROMOPT_TEST_TIMEOUT})
    endif()
    if(_seconds GREATER 20)
      list(APPEND _labels slow)
    endif()
    string(APPEND _script
      "set_tests_properties([==[${_test}]==] PROPERTIES TIMEOUT ${_timeout} LABELS [==[${_labels}]==])\n")
  endwhile()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${rel}/romopt_test_properties.cmake "${_script}")
  set_property(DIRECTORY ${dir} APPEND PROPERTY TEST_INCLUDE_FILES
    ${CMAKE_CURRENT_BINARY_DIR}/${rel}/romopt_test_properties.cmake)
endforeach()
