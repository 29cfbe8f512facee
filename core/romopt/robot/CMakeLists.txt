# robot: the robot spec (JSON + URDF), the Robot interface, inverse kinematics (Ceres), statics,
# left/right symmetrization.
target_sources(romopt_core PRIVATE robot_spec.cpp robot.cpp inverse_kinematics.cpp statics.cpp symmetrize.cpp)
if(NOT TARGET Ceres::ceres)
  message(FATAL_ERROR "romopt's robot area needs Ceres (Debian: libceres-dev)")
endif()
target_link_libraries(romopt_core PRIVATE Ceres::ceres)
