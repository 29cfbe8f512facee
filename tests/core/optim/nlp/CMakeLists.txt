romopt_add_test(NAME test_nlp_core SOURCES kkt_multipliers_test.cpp nlp_problem_test.cpp problem_view_test.cpp
  LABELS optim nlp)
