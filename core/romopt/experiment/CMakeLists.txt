target_sources(romopt_core PRIVATE experiment.cpp)
