# Operational-space controller: QP and tick times in a closed loop with Bullet (prints its figures).
romopt_add_bench(NAME bench_osc SOURCES bench_osc.cpp)
