romopt_add_plugin(NAME active_set_qp KIND qp_solver SOURCES active_set_qp.cpp)
