target_sources(romopt_core PRIVATE error.cpp signed_permutation.cpp)
