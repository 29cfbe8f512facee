# Controllers: the operational-space QP in a closed loop with Bullet, and the ROM planner (each
# prints its figures).
romopt_add_bench(NAME bench_osc SOURCES bench_osc.cpp)
romopt_add_bench(NAME bench_rom_planner SOURCES bench_rom_planner.cpp)
