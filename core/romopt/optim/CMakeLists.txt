# Optimization layer. NLP files (nlp_*) and QP files (qp_*) are added in separate calls.

# QP (dense): problem, solver interface, Goldfarb–Idnani dual active-set solver.
target_sources(romopt_core PRIVATE qp_problem.cpp qp_solver.cpp)
