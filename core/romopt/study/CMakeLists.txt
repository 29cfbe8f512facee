target_sources(romopt_core PRIVATE studies.cpp describe_study.cpp standing_study.cpp trajopt_study.cpp model_optimization_study.cpp simulate_study.cpp evaluate_study.cpp)
