# Every dependency comes from Debian 12's packages (scripts/setup.sh installs them).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
# Ipopt's headers live in <coin/...>; Debian ships only a pkg-config file for it.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
# Bullet's CMake config is unusable on Debian 12; use the double-precision pkg-config file.
pkg_check_modules(BULLET IMPORTED_TARGET bullet-float64)
find_package(Ceres QUIET)
# OpenMPI (Debian: libopenmpi-dev, openmpi-bin) for the mpi executor plugin and its test; optional.
find_package(MPI COMPONENTS C QUIET)
if(ROMOPT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(ROMOPT_BUILD_BENCH)
  find_package(benchmark QUIET)
endif()
