# Every dependency comes from Debian 12's packages (scripts/setup.sh installs them).
#
# Optional dependencies (Bullet, MuJoCo, OpenMPI, DART for a test, Google Benchmark, matplotlib for
# the plots) are skipped with a status line when missing, and what needs them is not built or its
# tests skip. With -DROMOPT_REQUIRE_ALL=ON (CI: .ci/run) each one missing is recorded through
# romopt_missing() and romopt_require_all_check(), at the end of the top-level CMakeLists.txt,
# stops the configure with a FATAL_ERROR that names them all and their Debian packages; the tests
# are then compiled with ROMOPT_REQUIRE_ALL=1, which turns their skips for a missing dependency
# into failures (tests/support/romopt_require.h).

# romopt_missing(<what> <debian packages> <what is lost without it>)
function(romopt_missing what debian consequence)
  if(ROMOPT_REQUIRE_ALL)
    set_property(GLOBAL APPEND PROPERTY ROMOPT_MISSING_DEPENDENCIES "${what} (Debian: ${debian}): ${consequence}")
    set_property(GLOBAL APPEND PROPERTY ROMOPT_MISSING_PACKAGES ${debian})
    message(STATUS "romopt: ${what} not found (Debian: ${debian}); ROMOPT_REQUIRE_ALL will stop the configure")
  else()
    message(STATUS "romopt: ${what} not found (apt-get install ${debian}): ${consequence}")
  endif()
endfunction()

# Called once, at the end of the configure: with ROMOPT_REQUIRE_ALL, anything missing is an error.
function(romopt_require_all_check)
  get_property(missing GLOBAL PROPERTY ROMOPT_MISSING_DEPENDENCIES)
  if(NOT ROMOPT_REQUIRE_ALL OR NOT missing)
    return()
  endif()
  get_property(packages GLOBAL PROPERTY ROMOPT_MISSING_PACKAGES)
  string(REPLACE " " ";" packages "${packages}")
  list(REMOVE_DUPLICATES packages)
  list(JOIN packages " " packages)
  list(JOIN missing "\n  - " lines)
  message(FATAL_ERROR "ROMOPT_REQUIRE_ALL is ON and these optional dependencies are missing:\n"
    "  - ${lines}\n"
    "Install them (sudo apt-get install ${packages}, or bash scripts/setup.sh), "
    "or configure with -DROMOPT_REQUIRE_ALL=OFF to build without them.")
endfunction()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
# Required in every build; the error names the Debian package.
# Ipopt's headers live in <coin/...>; Debian ships only a pkg-config file for it.
foreach(_romopt_req IN ITEMS "IPOPT;ipopt;coinor-libipopt-dev" "NLOPT;nlopt;libnlopt-dev libnlopt-cxx-dev"
                             "URDFDOM;urdfdom;liburdfdom-dev")
  list(GET _romopt_req 0 _var)
  list(GET _romopt_req 1 _module)
  list(GET _romopt_req 2 _debian)
  pkg_check_modules(${_var} IMPORTED_TARGET ${_module})
  if(NOT ${_var}_FOUND)
    message(FATAL_ERROR "romopt needs ${_module} (pkg-config ${_module}; Debian: apt-get install ${_debian})")
  endif()
endforeach()
# Bullet's CMake config is unusable on Debian 12; use the double-precision pkg-config file.
pkg_check_modules(BULLET IMPORTED_TARGET bullet-float64)
if(NOT TARGET PkgConfig::BULLET)
  romopt_missing("Bullet (pkg-config bullet-float64)" libbullet-dev
    "the bullet simulator plugin and the tests that walk in it are not built")
endif()
# BLAS through Debian's alternatives (libblas.so.3), not ATLAS's own libraries: CMake's FindBLAS
# (called for SuiteSparse inside Ceres's config) prefers ATLAS's libf77blas/libatlas, and Debian's
# Ceres target lists them too (it was built with ATLAS). Linked, they put ATLAS's dgemm_ first in
# every romopt process, where it also serves MUMPS inside Ipopt; Debian's ATLAS is built for
# generic x86-64. Without them libblas.so.3 resolves to the OpenBLAS that scripts/setup.sh
# installs (runtime CPU dispatch): Cassie's MUMPS factorizations take a third less time
# (docs/notes/2026-12-trajopt.md, "Trajopt speed, 20 Dec").
if(NOT DEFINED BLA_VENDOR)
  set(BLA_VENDOR Generic)
endif()
find_package(Ceres QUIET)
if(TARGET Ceres::ceres)
  get_target_property(_romopt_ceres_libs Ceres::ceres INTERFACE_LINK_LIBRARIES)
  list(FILTER _romopt_ceres_libs EXCLUDE REGEX "libf77blas|libatlas")
  set_target_properties(Ceres::ceres PROPERTIES INTERFACE_LINK_LIBRARIES "${_romopt_ceres_libs}")
endif()
# Ceres is required (core/romopt/robot); its error is given there.
# OpenMPI (Debian: libopenmpi-dev, openmpi-bin) for the mpi executor plugin and its test; optional.
find_package(MPI COMPONENTS C QUIET)
if(NOT TARGET MPI::MPI_C)
  romopt_missing("MPI for C (OpenMPI)" libopenmpi-dev "the mpi executor plugin and its test are not built")
elseif(ROMOPT_BUILD_TESTS AND NOT MPIEXEC_EXECUTABLE)
  romopt_missing("mpiexec (OpenMPI)" openmpi-bin "the mpi executor's test is not built")
endif()
if(ROMOPT_BUILD_TESTS)
  find_package(GTest)
  if(NOT GTest_FOUND)
    message(FATAL_ERROR "the tests need GoogleTest (Debian: apt-get install libgtest-dev libgmock-dev); "
      "or configure with -DROMOPT_BUILD_TESTS=OFF")
  endif()
  include(GoogleTest)
elseif(ROMOPT_REQUIRE_ALL)
  romopt_missing("the test suite (ROMOPT_BUILD_TESTS is OFF)" "libgtest-dev libgmock-dev"
    "nothing is tested; configure with -DROMOPT_BUILD_TESTS=ON")
endif()
if(ROMOPT_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(NOT TARGET benchmark::benchmark)
    romopt_missing("Google Benchmark" libbenchmark-dev "bench_qp and bench_multibody are not built")
  endif()
endif()
# Plots (romopt/io/plot.cpp) run /usr/bin/python3 with matplotlib at run time, and skip with a
# warning without them; so do the tests' plot checks.
if(ROMOPT_REQUIRE_ALL)
  execute_process(COMMAND /usr/bin/python3 -c "import matplotlib" RESULT_VARIABLE _romopt_mpl
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT _romopt_mpl EQUAL 0)
    romopt_missing("/usr/bin/python3 with matplotlib" "python3 python3-matplotlib"
      "the studies write no plots and the tests skip their plot checks")
  endif()
endif()
# The result viewer (romopt/viewer) inlines Debian's three.js into every page it writes, read at
# run time from this file; without it the studies write no viewer (a warning).
find_file(ROMOPT_THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
if(NOT ROMOPT_THREE_JS OR NOT EXISTS "${ROMOPT_THREE_JS}")
  set(ROMOPT_THREE_JS /usr/share/javascript/three/three.min.js)
  romopt_missing("three.js (/usr/share/javascript/three/three.min.js)" libjs-three
    "the studies write no viewer pages and the viewer tests skip")
endif()
# The viewer's browser tests (tests/core/viewer) load the pages in headless Chromium.
find_program(ROMOPT_CHROMIUM NAMES chromium chromium-browser PATHS /usr/bin)
if(ROMOPT_BUILD_TESTS AND (NOT ROMOPT_CHROMIUM OR NOT EXISTS "${ROMOPT_CHROMIUM}"))
  romopt_missing("Chromium (headless, for the viewer's browser tests)" chromium
    "the viewer's browser tests skip")
endif()
