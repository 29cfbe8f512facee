#pragma once
// Helpers shared by the simulator plugin tests: robots, a standing controller, energies.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/statics.h"
#include "romopt/sim/simulator.h"

namespace romopt::sim::testing {

inline std::shared_ptr<robot::Robot> make_robot(const std::string& name, const nlohmann::json& options = {}) {
  return plugin::Registry::global().create<robot::Robot>(name, options.is_null() ? nlohmann::json::object() : options);
}

inline std::shared_ptr<Simulator> make_sim(const std::string& name, const nlohmann::json& options = {}) {
  return plugin::Registry::global().create<Simulator>(name, options.is_null() ? nlohmann::json::object() : options);
}

/// Gravity compensation (least-norm static torques with every stance foot on the ground) plus a
/// joint PD around the pose: u = u_static + Kp (q* − q) − Kd q̇ on the actuated joints.
struct StandingController {
  StandingController(const robot::Robot& robot, const Eigen::VectorXd& pose, double kp, double kd)
      : robot_(robot), pose_(pose), kp_(kp), kd_(kd) {
    u_static = robot::static_torques(robot, pose, robot.spec().standing.stance_feet).u;
  }
  Eigen::VectorXd operator()(const SimState& s) const {
    Eigen::VectorXd u = u_static;
    for (int i = 0; i < robot_.nu(); ++i) {
      const auto& a = robot_.spec().actuators[i];
      const int iq = robot_.spec().joints[a.joint_index].q_index, iv = a.v_index;
      u[i] += kp_ * (pose_[iq] - s.q[iq]) - kd_ * s.v[iv];
    }
    return u;
  }
  /// The controller's stored energy: Σ ½ Kp (q − q*)² − u_static·(q − q*) over the actuated
  /// joints. With the robot's energy it makes a Lyapunov function of the closed loop (it can only
  /// fall: Kd and the joint damping dissipate).
  double potential(const Eigen::VectorXd& q) const {
    double e = 0.0;
    for (int i = 0; i < robot_.nu(); ++i) {
      const auto& a = robot_.spec().actuators[i];
      const int iq = robot_.spec().joints[a.joint_index].q_index;
      const double d = q[iq] - pose_[iq];
      e += 0.5 * kp_ * d * d - u_static[i] * d;
    }
    return e;
  }
  Eigen::VectorXd u_static;

 private:
  const robot::Robot& robot_;
  Eigen::VectorXd pose_;
  double kp_, kd_;
};

/// Kinetic + potential energy of (q, v) with the robot's model (armature included).
inline double energy(const robot::Robot& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  multibody::Data<double> d(robot.model());
  multibody::forwardKinematics<double>(robot.model(), d, q, v);
  return multibody::kineticEnergy<double>(robot.model(), d, v) + multibody::potentialEnergy<double>(robot.model(), d);
}

/// Base position (floating: q[0..2]; planar: x, 0, z).
inline Eigen::Vector3d base_position(const robot::Robot& robot, const Eigen::VectorXd& q) {
  if (robot.spec().base_type == robot::BaseType::kFloating) return q.head<3>();
  return Eigen::Vector3d(q[0], 0.0, q[1]);
}

/// Centre-of-mass velocity (world).
inline Eigen::Vector3d com_velocity(const robot::Robot& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  multibody::Data<double> d(robot.model());
  multibody::forwardKinematics<double>(robot.model(), d, q, v);
  multibody::centerOfMass<double>(robot.model(), d);
  return multibody::centerOfMassVelocity<double>(robot.model(), d);
}

}  // namespace romopt::sim::testing
