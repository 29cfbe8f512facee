target_sources(romopt_app PRIVATE experiment.cpp)
