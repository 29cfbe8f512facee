target_sources(romopt_core PRIVATE executor.cpp)
