romopt_add_plugin(NAME serial KIND executor SOURCES serial_executor.cpp)
