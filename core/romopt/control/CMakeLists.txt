# control: pieces the closed-loop controller and the trajectory optimization share (the swing
# foot spline).
target_sources(romopt_core PRIVATE swing_foot_spline.cpp)
