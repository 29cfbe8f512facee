# Real-time factor of the simulator plugins (bullet, mujoco) stepping a standing Cassie (prints its figures).
romopt_add_bench(NAME bench_sims SOURCES bench_sims.cpp)
