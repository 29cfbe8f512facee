target_sources(romopt_core PRIVATE atomic_file.cpp json_file.cpp result_dir.cpp plot.cpp progress.cpp)
