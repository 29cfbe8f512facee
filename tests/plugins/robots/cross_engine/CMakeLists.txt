# Cross-check of the multibody dynamics against DART (Debian: libdart-dev libdart-utils-urdf-dev),
# loading the same URDFs. Without DART the test builds and skips (with ROMOPT_REQUIRE_ALL the
# configure stops instead).
romopt_add_test(NAME test_robot_cross_engine SOURCES cross_engine_test.cpp LABELS robots)
target_include_directories(test_robot_cross_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
find_package(DART 6.12 QUIET CONFIG COMPONENTS utils-urdf)
if(DART_FOUND AND TARGET dart-utils-urdf)
  target_link_libraries(test_robot_cross_engine PRIVATE dart dart-utils-urdf)
  target_compile_definitions(test_robot_cross_engine PRIVATE ROMOPT_HAVE_DART=1)
else()
  romopt_missing("DART 6.12 with utils-urdf" "libdart-dev libdart-utils-urdf-dev"
    "test_robot_cross_engine skips its cross-check against DART")
  target_compile_definitions(test_robot_cross_engine PRIVATE ROMOPT_HAVE_DART=0)
endif()
