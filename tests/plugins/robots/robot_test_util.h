#pragma once
// Helpers shared by the robot plugin tests.
#include <Eigen/Core>
#include <random>

#include "romopt/multibody/model.h"
#include "romopt/robot/robot.h"

namespace romopt::robot::testing {

/// A random state: joints uniform within their limits (±1 where unlimited), a random unit
/// quaternion, base position in [-1, 1]³, velocities uniform in [-2, 2].
inline void random_state(const Robot& robot, unsigned seed, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  q = multibody::randomConfiguration(robot.model(), seed);
  std::mt19937 rng(seed * 7919u + 1u);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  v.resize(robot.nv());
  for (int i = 0; i < robot.nv(); ++i) v[i] = u(rng);
}

inline double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

}  // namespace romopt::robot::testing
