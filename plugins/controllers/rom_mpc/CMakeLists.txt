# Controller plugin `rom_mpc`: the ROM MPC planner + walking FSM + swing-foot splines + OSC.
romopt_add_plugin(NAME rom_mpc KIND controller SOURCES rom_mpc.cpp)
