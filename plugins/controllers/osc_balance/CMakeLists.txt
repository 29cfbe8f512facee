# Controller plugin `osc_balance`: stands and squats with the operational-space controller.
romopt_add_plugin(NAME osc_balance KIND controller SOURCES osc_balance.cpp)
