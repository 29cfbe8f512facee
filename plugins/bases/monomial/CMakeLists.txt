romopt_add_plugin(NAME monomial KIND basis SOURCES monomial.cpp)
