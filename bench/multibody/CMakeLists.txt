# Google Benchmark of the multibody algorithms on Cassie (random states). The algorithms are
# header templates, so they are compiled with this target's flags (Release: -O3 -DNDEBUG; with
# ROMOPT_NATIVE=ON also -march=native).
if(TARGET benchmark::benchmark)
  romopt_add_bench(NAME bench_multibody SOURCES bench_multibody.cpp LIBS benchmark::benchmark)
endif()
