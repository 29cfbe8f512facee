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
# OpenMPI (Debian: libopenmpi-dev, openmpi-bin) for the mpi executor plugin and its test; optional.
find_package(MPI COMPONENTS C QUIET)
if(ROMOPT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(ROMOPT_BUILD_BENCH)
  find_package(benchmark QUIET)
endif()
