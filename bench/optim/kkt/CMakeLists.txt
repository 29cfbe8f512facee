# The KKT systems Ipopt factors: an LD_PRELOAD interposer of MUMPS that times and dumps them, and
# the ipopt plugin's block LDLT (plugins/solvers/ipopt/kkt/block_ldl.h) compared with MUMPS on the
# dumps (docs/notes/2026-12-trajopt.md, "a KKT solver of its own").
# (ROMOPT_DMUMPS_* come from plugins/solvers/ipopt/CMakeLists.txt.)
if(ROMOPT_DMUMPS_INCLUDE AND ROMOPT_MUMPS_SEQ_INCLUDE AND ROMOPT_DMUMPS_SEQ AND TARGET romopt_ipopt_block_ldl)
  add_library(romopt_kkt_dump MODULE kkt_dump.c)
  target_include_directories(romopt_kkt_dump PRIVATE ${ROMOPT_DMUMPS_INCLUDE} ${ROMOPT_MUMPS_SEQ_INCLUDE})
  target_link_libraries(romopt_kkt_dump PRIVATE ${CMAKE_DL_LIBS} romopt_warnings)
  set_target_properties(romopt_kkt_dump PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  romopt_add_bench(NAME bench_kkt_ldl SOURCES bench_kkt_ldl.cpp LIBS romopt_ipopt_block_ldl ${ROMOPT_DMUMPS_SEQ})
  target_include_directories(bench_kkt_ldl PRIVATE ${ROMOPT_DMUMPS_INCLUDE} ${ROMOPT_MUMPS_SEQ_INCLUDE})
else()
  message(STATUS "bench_kkt_ldl: MUMPS headers (libmumps-headers-dev) not found; not built")
endif()
