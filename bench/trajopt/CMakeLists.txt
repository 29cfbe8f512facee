romopt_add_bench(NAME bench_trajopt SOURCES bench_trajopt.cpp)
