#pragma once
// Static equilibrium: the joint torques (and constraint forces) that hold a pose.
#include <Eigen/Core>
#include <vector>

namespace romopt::robot {

class Robot;

/// Solution of B u + Jᵀ λ = g(q) (g: generalized gravity, M v̇ + h = B u + Jᵀ λ at v = v̇ = 0)
/// with J the contact rows of the given feet and the loop closures (Robot::contact_constraints
/// order). Of all solutions, the one of least ‖u‖² + 1e-6 ‖λ‖²/(m g)² (the static torques a
/// controller would need at least).
struct StaticTorques {
  Eigen::VectorXd u;        ///< nu, N·m
  Eigen::VectorXd lambda;   ///< constraint forces (contact forces in world axes, N; loop forces)
  double residual = 0;      ///< ‖B u + Jᵀλ − g‖∞: > 1e-6 means the pose cannot be held
  double max_limit_ratio = 0;  ///< max |u_i| / torque_limit_i
  bool within_limits = false;  ///< residual small and every |u_i| ≤ its limit
  double min_normal_force = 0; ///< smallest vertical contact force over the contact points (N)
};

StaticTorques static_torques(const Robot& robot, const Eigen::VectorXd& q, const std::vector<int>& feet);

}  // namespace romopt::robot
