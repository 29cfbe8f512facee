romopt_add_test(NAME test_qp_goldfarb_idnani SOURCES qp_goldfarb_idnani_test.cpp LABELS optim qp)
romopt_add_test(NAME test_qp_alloc SOURCES qp_alloc_test.cpp LABELS optim qp)
