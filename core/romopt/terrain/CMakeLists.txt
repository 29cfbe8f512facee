# terrain: the ground (a plane, or a course of planar tiles) that simulators load and controllers
# plan on.
target_sources(romopt_core PRIVATE terrain.cpp)
