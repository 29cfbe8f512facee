romopt_add_test(NAME test_multibody SOURCES model_test.cpp dynamics_test.cpp constraints_test.cpp
  LABELS multibody)
