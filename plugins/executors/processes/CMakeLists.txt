romopt_add_plugin(NAME processes KIND executor SOURCES processes_executor.cpp)
