romopt_add_test(NAME test_robot_spec SOURCES robot_spec_test.cpp inverse_kinematics_test.cpp LABELS robots)
romopt_add_test(NAME test_robot_symmetrize SOURCES symmetrize_test.cpp LABELS robots)
