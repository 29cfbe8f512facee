#pragma once
// What an on-board controller does about its robot's series springs when its model has them
// fixed (the proxy plant with its springs free): a spring between a motor's joint and the link it
// drives (Cassie's knee spring between the knee and the shin) is read on the link's side, and the
// motor's command closes a loop on the torque the spring transmits, with damping of its
// deflection. The spring's own encoder gives its deflection, as Cassie's do. Without this the
// lightly damped spring modes (knee: 1500 N·m/rad against the reflected rotor inertia, ζ ≈ 0.05)
// are driven by an OSC tuned on the rigid model, and the robot does not stand (docs/sims.md).
//
//   SpringCompensation c(model_spec, plant_spec, plant_model, options, "exp.json:/settings/proxy");
//   c.read(plant_q, plant_v, q, v);    // q, v: the model's coordinates of the plant's state
//   controller.compute(t, q, v, u);
//   c.command(plant_q, plant_v, u);    // u += torque feedback and damping at each series spring
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/multibody/model.h"
#include "romopt/robot/robot_spec.h"

namespace romopt::closed_loop {

/// The proxy's `spring_compensation` (docs/sims.md, "The proxy plant").
struct SpringCompensationOptions {
  bool enabled = false;
  bool link_side = true;         ///< the motor joint read as motor + spring (the link's angle and rate)
  double damping = 30.0;         ///< N·m·s/rad on the spring's deflection rate, through the motor
  double torque_feedback = 0.5;  ///< gain on (commanded − transmitted) torque, added to the command

  /// Reads {"link_side", "damping", "torque_feedback"} (each optional; `{}`: the defaults).
  /// InputError naming `at` + "/key": not an object, an unknown key, a wrong type, damping not in
  /// [0, 1000] N·m·s/rad, torque_feedback not in [0, 10].
  static SpringCompensationOptions from_json(const nlohmann::json& j, const std::string& at);
  /// null when off.
  nlohmann::json to_json() const;
};

class SpringCompensation {
 public:
  /// One series spring: a plant-only joint with a stiffness whose body hangs on a body moved by an
  /// actuated joint of the model, about a parallel axis.
  struct Series {
    std::string spring, joint, actuator;
    int spring_q = -1, spring_v = -1;  ///< in the plant's q, v
    int model_q = -1, model_v = -1;    ///< the motor joint's, in the model's q, v
    int model_u = -1;                  ///< its actuator, in the model's u
    double sign = 1;                   ///< +1: the spring's axis is the joint's; −1: opposite
    double stiffness = 0, reference = 0;
  };

  /// None (every call a no-op).
  SpringCompensation() = default;
  /// InputError naming `at` when options are on and the plant has no series spring.
  SpringCompensation(const robot::RobotSpec& model, const robot::RobotSpec& plant, const multibody::Model& plant_model,
                     const SpringCompensationOptions& options, const std::string& at);

  /// With link_side: each motor joint of `q`, `v` (the model's coordinates of the plant's state)
  /// gets its spring's deflection and rate added.
  void read(const Eigen::VectorXd& plant_q, const Eigen::VectorXd& plant_v, Eigen::VectorXd& q, Eigen::VectorXd& v) const;
  /// The inverse of read: the springs' deflection and rate taken back out of the motor joints.
  void unread(const Eigen::VectorXd& plant_q, const Eigen::VectorXd& plant_v, Eigen::VectorXd& q, Eigen::VectorXd& v) const;
  /// u (the model's inputs, as the controller computed them) at each series spring's actuator:
  /// u + torque_feedback · (u − τ_spring) + damping · δ̇, τ_spring = −stiffness · (δ − reference).
  void command(const Eigen::VectorXd& plant_q, const Eigen::VectorXd& plant_v, Eigen::VectorXd& u) const;

  const std::vector<Series>& series() const { return series_; }
  const SpringCompensationOptions& options() const { return options_; }

 private:
  SpringCompensationOptions options_;
  std::vector<Series> series_;
};

}  // namespace romopt::closed_loop
