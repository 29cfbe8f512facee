# Ipopt 3.11 (Debian coinor-libipopt-dev, MUMPS): nlp_solver "ipopt" and qp_solver "ipopt".
romopt_add_plugin(NAME ipopt KIND nlp_solver
  SOURCES ipopt_plugin.cpp ipopt_options.cpp ipopt_nlp_solver.cpp ipopt_qp_solver.cpp ipopt_kkt_solver.cpp ipopt_timing.cpp
  LIBS PkgConfig::IPOPT ${CMAKE_DL_LIBS})

# The block LDLT KKT solver (kkt/block_ldl.h), and the library that offers it to Ipopt under
# MA27's calling convention, with MUMPS as its fall-back (kkt/ma27_abi.cpp; SONAME libhsl.so, in
# the folder ipopt/ beside the plugin, which loads it for `kkt_solver: "block_ldl"`). In a
# subfolder and not named romopt_*, so the registry does not take it for a plugin.
find_library(ROMOPT_CAMD_LIBRARY NAMES camd REQUIRED)
add_library(romopt_ipopt_block_ldl STATIC kkt/block_ldl.cpp kkt/block_ldl_factor.cpp)
set_target_properties(romopt_ipopt_block_ldl PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
target_include_directories(romopt_ipopt_block_ldl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kkt)
target_link_libraries(romopt_ipopt_block_ldl PUBLIC ${ROMOPT_CAMD_LIBRARY} PRIVATE romopt_warnings)

find_path(ROMOPT_DMUMPS_INCLUDE dmumps_c.h REQUIRED)
find_path(ROMOPT_MUMPS_SEQ_INCLUDE mpi.h PATHS /usr/include/mumps_seq NO_DEFAULT_PATH REQUIRED)
find_library(ROMOPT_DMUMPS_SEQ NAMES dmumps_seq REQUIRED)
add_library(romopt_ipopt_kkt SHARED kkt/ma27_abi.cpp)
target_include_directories(romopt_ipopt_kkt PRIVATE ${ROMOPT_DMUMPS_INCLUDE} ${ROMOPT_MUMPS_SEQ_INCLUDE})
target_link_libraries(romopt_ipopt_kkt PRIVATE romopt_ipopt_block_ldl ${ROMOPT_DMUMPS_SEQ} romopt_warnings)
set_target_properties(romopt_ipopt_kkt PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${ROMOPT_BUILD_PLUGIN_DIR}/ipopt
  NO_SONAME ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_options(romopt_ipopt_kkt PRIVATE -Wl,-soname,libhsl.so)
add_dependencies(romopt_plugin_ipopt romopt_ipopt_kkt)
install(TARGETS romopt_ipopt_kkt LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/romopt/plugins/ipopt)
