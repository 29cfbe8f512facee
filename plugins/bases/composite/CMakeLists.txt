romopt_add_plugin(NAME composite KIND basis SOURCES composite.cpp)
