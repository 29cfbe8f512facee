target_sources(romopt_app PRIVATE run.cpp)
