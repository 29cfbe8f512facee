romopt_add_test(NAME test_terrain SOURCES terrain_test.cpp LABELS terrain)
