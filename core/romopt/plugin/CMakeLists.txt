target_sources(romopt_core PRIVATE library.cpp options.cpp registry.cpp)
