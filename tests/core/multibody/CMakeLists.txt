romopt_add_test(NAME test_multibody SOURCES model_test.cpp dynamics_test.cpp constraints_test.cpp
  LABELS multibody)
if(TARGET Ceres::ceres)
  romopt_add_test(NAME test_multibody_jet SOURCES jet_test.cpp LIBS Ceres::ceres LABELS multibody)
endif()
