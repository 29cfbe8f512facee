target_sources(romopt_core PRIVATE simulator.cpp simulate.cpp gait_analysis.cpp pushes.cpp)
