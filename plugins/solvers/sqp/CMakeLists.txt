# Dense SQP for small NLPs (the ROM planner's, ~100 variables): QP subproblems by core's
# Goldfarb-Idnani solver (romopt/optim/qp_goldfarb_idnani.h). Not for the large trajopt NLPs.
romopt_add_plugin(NAME sqp KIND nlp_solver SOURCES sqp_plugin.cpp)
