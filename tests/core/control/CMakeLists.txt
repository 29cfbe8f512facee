romopt_add_test(NAME test_control SOURCES swing_foot_spline_test.cpp LABELS control)
