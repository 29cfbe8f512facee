# Optimization layer. NLP files (nlp_*) and QP files (qp_*) are added in separate calls.

# QP (dense): problem, solver interface, Goldfarb–Idnani dual active-set solver.
target_sources(romopt_core PRIVATE qp_problem.cpp qp_solver.cpp qp_kkt.cpp qp_goldfarb_idnani.cpp)

# NLP (sparse): problem/solver interfaces, guarded evaluation, KKT multiplier recovery
# (SuiteSparseQR from Debian's libsuitesparse-dev; headers in /usr/include/suitesparse).
target_sources(romopt_core PRIVATE nlp_problem.cpp nlp_solver.cpp nlp_evaluator.cpp kkt_multipliers.cpp)
# Coloured finite-difference Hessian of the Lagrangian (for problems without hessian()).
target_sources(romopt_core PRIVATE lagrangian_hessian_fd.cpp)
find_path(ROMOPT_SUITESPARSE_INCLUDE_DIR SuiteSparseQR.hpp PATH_SUFFIXES suitesparse REQUIRED)
find_library(ROMOPT_SPQR_LIBRARY spqr REQUIRED)
find_library(ROMOPT_CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(ROMOPT_SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
target_include_directories(romopt_core PRIVATE ${ROMOPT_SUITESPARSE_INCLUDE_DIR})
target_link_libraries(romopt_core PRIVATE ${ROMOPT_SPQR_LIBRARY} ${ROMOPT_CHOLMOD_LIBRARY}
  ${ROMOPT_SUITESPARSECONFIG_LIBRARY})
