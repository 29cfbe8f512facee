cmake_minimum_required(VERSION 3.25)
project(romopt VERSION 0.1.0 LANGUAGES C CXX)

# Task-optimal reduced-order models of legged robots.
# Layout: core/ (romopt_core, the interfaces and algorithms), plugins/<kind>/ (one MODULE
# library per plugin, loaded at run time), app/ (romopt_app: experiments, studies, the run
# protocol), cli/ (the `romopt` program), tests/, bench/.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ROMOPT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ROMOPT_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(ROMOPT_NATIVE "Compile with -march=native" OFF)
# CI (.ci/run) turns this on: a missing optional dependency (Bullet, MuJoCo, OpenMPI, DART, Google
# Benchmark, matplotlib) stops the configure instead of leaving out what needs it, and the tests'
# skips for a missing dependency or plugin become failures (cmake/RomoptDependencies.cmake).
option(ROMOPT_REQUIRE_ALL "Fail instead of skipping when an optional dependency is missing (CI)" OFF)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RomoptWarnings)
include(RomoptDependencies)
include(RomoptPlugin)

# Where plugins land: the build tree's plugin folder and the install prefix's.
set(ROMOPT_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/romopt/plugins)
# Plugins sit in <dir of libromopt_core.so>/romopt/plugins, in the build tree as when installed.
set(ROMOPT_BUILD_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/romopt/plugins)
file(MAKE_DIRECTORY ${ROMOPT_BUILD_PLUGIN_DIR})
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(app)
add_subdirectory(cli)

if(ROMOPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROMOPT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(RomoptInstall)

# Last: with ROMOPT_REQUIRE_ALL, every optional dependency found above must have been found.
romopt_require_all_check()
