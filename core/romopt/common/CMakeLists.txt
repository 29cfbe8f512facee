target_sources(romopt_core PRIVATE error.cpp)
