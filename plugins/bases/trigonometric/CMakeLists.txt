romopt_add_plugin(NAME trigonometric KIND basis SOURCES trigonometric.cpp)
