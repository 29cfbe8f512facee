# romopt_app: the application layer above the library, linked by the CLI (and the tests of this
# layer). It holds what `romopt run` and `romopt validate` do with an experiment file: the
# experiment schema, the studies and the run protocol. Plugins never link it: they see core only.
# Each area lives in app/romopt/<area>/ and adds its files with target_sources(romopt_app ...);
# it is included as "romopt/<area>/x.h" like an area of core.
add_library(romopt_app SHARED)
add_library(romopt::app ALIAS romopt_app)
set_target_properties(romopt_app PROPERTIES
  OUTPUT_NAME romopt_app
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET default
  VISIBILITY_INLINES_HIDDEN OFF
  INSTALL_RPATH "$ORIGIN")
target_include_directories(romopt_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(romopt_app PUBLIC romopt::core PRIVATE romopt_warnings)
target_compile_definitions(romopt_app PRIVATE ROMOPT_VERSION="${PROJECT_VERSION}")  # run.json's

# Areas, in dependency order, as ROMOPT_CORE_AREAS (core/CMakeLists.txt): the graph is AREAS in
# scripts/check_layers.py, drawn in docs/ARCHITECTURE.md.
set(ROMOPT_APP_AREAS experiment study run)
foreach(area IN LISTS ROMOPT_APP_AREAS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/romopt/${area}/CMakeLists.txt)
    add_subdirectory(romopt/${area})
  endif()
endforeach()
