# bench_qp: the active_set_qp solver on an operational-space-controller-shaped QP
# (50 variables, 14 equality rows, 16 friction-pyramid rows, bounds), cold and warm.
if(TARGET benchmark::benchmark)
  romopt_add_bench(NAME bench_qp SOURCES bench_qp.cpp LIBS benchmark::benchmark)
endif()
