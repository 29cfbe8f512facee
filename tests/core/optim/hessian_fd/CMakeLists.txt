# The coloured finite-difference Hessian of the Lagrangian (core/romopt/optim/lagrangian_hessian_fd.h)
# against exact Hessians of the NLP test problems (tests/plugins/solvers/nlp_conformance).
romopt_add_test(NAME test_lagrangian_hessian_fd SOURCES lagrangian_hessian_fd_test.cpp
  LIBS romopt_nlp_test_problems LABELS optim nlp)
