target_sources(romopt_app PRIVATE studies.cpp describe_study.cpp standing_study.cpp trajopt_study.cpp model_optimization_study.cpp simulate_study.cpp
  track_study.cpp vector_field_study.cpp compare_bases_study.cpp evaluate_study.cpp gait_library_study.cpp push_recovery_study.cpp checkpoint_fingerprint.cpp closed_loop_run.cpp create_executor.cpp)
