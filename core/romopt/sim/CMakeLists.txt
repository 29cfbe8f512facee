target_sources(romopt_core PRIVATE terrain.cpp simulator.cpp simulate.cpp gait_analysis.cpp)
