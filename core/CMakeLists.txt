# romopt_core: the shared library every plugin, the application layer (app/) and the CLI link against.
# Each area of core lives in core/romopt/<area>/ with its headers and sources side by side and a
# CMakeLists.txt that adds its files with target_sources(romopt_core ...).
add_library(romopt_core SHARED)
add_library(romopt::core ALIAS romopt_core)
set_target_properties(romopt_core PROPERTIES
  OUTPUT_NAME romopt_core
  EXPORT_NAME core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET default
  VISIBILITY_INLINES_HIDDEN OFF
  INSTALL_RPATH "$ORIGIN")
target_include_directories(romopt_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(romopt_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE romopt_warnings ${CMAKE_DL_LIBS})
target_compile_definitions(romopt_core PRIVATE
  ROMOPT_BUILD_PLUGIN_DIR="${ROMOPT_BUILD_PLUGIN_DIR}"
  ROMOPT_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${ROMOPT_PLUGIN_INSTALL_DIR}"
  ROMOPT_VERSION="${PROJECT_VERSION}"
  ROMOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Areas, in dependency order: each after every area it may use. The graph is AREAS in
# scripts/check_layers.py, drawn in docs/ARCHITECTURE.md; the check_layers test holds the includes
# of core and this list to it. No area of core uses the application layer (app/). An area's folder may be absent while it is being written.
set(ROMOPT_CORE_AREAS common optim plugin io exec multibody terrain robot rom sim control closed_loop trajopt modelopt
  viewer)
foreach(area IN LISTS ROMOPT_CORE_AREAS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/romopt/${area}/CMakeLists.txt)
    add_subdirectory(romopt/${area})
  endif()
endforeach()
