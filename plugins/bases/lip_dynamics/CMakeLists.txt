romopt_add_plugin(NAME lip_dynamics KIND basis SOURCES lip_dynamics.cpp)
