# closed_loop: a simulator run under a controller plugin, the one place that knows both sim and
# control.
target_sources(romopt_core PRIVATE estimator.cpp proxy.cpp sensors.cpp simulate.cpp spring_compensation.cpp)
