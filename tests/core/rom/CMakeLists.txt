romopt_add_test(NAME test_rom SOURCES bases_test.cpp rom_test.cpp LABELS rom)
