#pragma once
// The robot spec: everything about a robot that its URDF does not say — base type, actuators
// (gear ratios, rotor inertias, torque limits), contact points grouped per foot, loop closures,
// friction, the left/right mirror map and named nominal poses.
//
// A spec is data: a JSON file per robot (plugins/robots/<name>/<name>.spec.json, documented in
// docs/robots.md), parsed together with the URDF it names and validated; every problem throws
// romopt::InputError naming the file and the JSON pointer or URDF element.
//
// Coordinates (the multibody conventions):
//   floating base: q = [p (3, world), quaternion qx qy qz qw, joints], v = [base linear velocity
//                  in the base frame (3), base angular velocity in the base frame (3), joint rates]
//   planar base:   q = v-layout = [x, z, pitch, joints]
//   fixed base:    q = v-layout = [joints]
// Moving joints appear in the multibody model's order (URDF depth-first, children in file
// order). Units: SI (m, kg, rad, N·m, N·m·s/rad, kg·m²).
#include <Eigen/Core>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "romopt/common/signed_permutation.h"
#include "romopt/multibody/model.h"

namespace romopt::robot {

using multibody::BaseType;
const char* to_string(BaseType t);

/// The mirror maps (q, v, u) are signed permutations (common/signed_permutation.h).
using romopt::SignedPermutation;

/// One moving (1-dof) joint of the model, in v order.
struct JointSpec {
  std::string name;
  std::string type;  ///< "revolute", "continuous" or "prismatic"
  int q_index = -1;  ///< index in q
  int v_index = -1;  ///< index in v
  double lower = -std::numeric_limits<double>::infinity();  ///< position limit
  double upper = std::numeric_limits<double>::infinity();
  double velocity_limit = std::numeric_limits<double>::infinity();
  double effort_limit = std::numeric_limits<double>::infinity();  ///< the URDF's <limit effort>
  double damping = 0;   ///< viscous damping, N·m·s/rad (URDF <dynamics damping>, or the spec's)
  double armature = 0;  ///< reflected rotor inertia added to M(v_index, v_index), kg·m²
  /// A torsional spring τ = −stiffness · (q − spring_reference), N·m/rad (the spec's; URDF has no
  /// spring element). The simulators apply it; the multibody model's dynamics do not contain it
  /// (a spring-loaded robot is a plant to simulate, not a model the optimizers plan on).
  double stiffness = 0;
  double spring_reference = 0;  ///< rad (or m)
};

struct ActuatorSpec {
  std::string name;
  std::string joint;
  int joint_index = -1;  ///< into RobotSpec::joints
  int v_index = -1;      ///< the column's nonzero row in B
  double gear_ratio = 1;
  double rotor_inertia = 0;  ///< kg·m², on the motor side
  double torque_limit = std::numeric_limits<double>::infinity();  ///< in use, at the joint, N·m
  double urdf_torque_limit = std::numeric_limits<double>::infinity();  ///< the spec's (URDF) limit
  std::optional<double> motor_torque_limit;  ///< at the motor, N·m (× gear = at the joint)
  double armature() const { return rotor_inertia * gear_ratio * gear_ratio; }
};

struct ContactPointSpec {
  std::string name;
  std::string frame;  ///< a URDF link
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< in `frame`
  int foot = -1;  ///< index into RobotSpec::feet
};

/// A foot: the contact points that touch down together (a point foot has one, Cassie's line foot
/// two: front and rear).
struct FootSpec {
  std::string name;
  std::string frame;
  std::vector<ContactPointSpec> points;
  /// An axis of `frame` that is horizontal when the foot is flat (needed for a line foot, whose
  /// points alone leave the roll about the line free). Optional.
  std::optional<Eigen::Vector3d> flat_axis;
};

/// ‖p_a − p_b‖ = distance, with p_a = point_a in frame_a and p_b = point_b in frame_b (world).
struct LoopClosureSpec {
  std::string name;
  std::string frame_a;
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();
  std::string frame_b;
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();
  double distance = 0;
};

/// Options of the standing-pose search (RobotSpec::standing; see inverse_kinematics.h).
struct StandingSpec {
  double pelvis_height = 1.0;   ///< height of the base frame's origin above the ground, m
  std::string guess;            ///< name of a pose in RobotSpec::poses to start from
  std::vector<int> stance_feet; ///< feet on the ground (indices into RobotSpec::feet)
};

struct RobotSpec {
  std::string name;
  std::string description;
  std::string spec_file;  ///< where the spec came from (for messages)
  std::string urdf_file;  ///< the URDF's name as the spec gives it
  std::string urdf_text;  ///< the URDF itself

  BaseType base_type = BaseType::kFloating;
  std::string base_link;
  int nq = 0, nv = 0, nu = 0;
  int base_nq = 0, base_nv = 0;  ///< 7/6 floating, 3/3 planar, 0/0 fixed
  std::vector<std::string> q_names, v_names;  ///< "base_x", ..., then joint names

  std::vector<JointSpec> joints;  ///< moving joints, in v order
  std::vector<ActuatorSpec> actuators;
  Eigen::MatrixXd B;           ///< nv × nu actuation matrix (joint torque = B u)
  Eigen::VectorXd q_lower, q_upper;  ///< nq position bounds (base: ±inf, quaternion [-1, 1])
  Eigen::VectorXd torque_limit;      ///< nu, in use
  Eigen::VectorXd damping;           ///< nv (zero on the base)
  Eigen::VectorXd armature;          ///< nv (zero on the base)
  Eigen::VectorXd stiffness;         ///< nv: joint springs (JointSpec::stiffness; zero on the base)
  /// True when some joint has a spring (stiffness > 0).
  bool has_springs() const;

  std::vector<FootSpec> feet;
  std::vector<LoopClosureSpec> loop_closures;
  double friction_coefficient = 1.0;

  SignedPermutation mirror_q, mirror_v, mirror_u;
  std::vector<int> mirror_feet;  ///< foot i maps to foot mirror_feet[i]

  std::map<std::string, Eigen::VectorXd> poses;  ///< named nominal poses (q), within limits
  StandingSpec standing;

  nlohmann::json source;  ///< the spec JSON as read
  /// True when the model and points were made exactly left/right symmetric (symmetrize.h).
  bool symmetrized = false;

  /// q with the base at the origin (identity orientation) and every joint at 0.
  Eigen::VectorXd neutral_q() const;
  /// Index into `joints` of the joint called `name`, or -1.
  int joint_index(const std::string& name) const;
  int foot_index(const std::string& name) const;
  /// Every contact point of every foot, feet in order.
  std::vector<ContactPointSpec> contact_points() const;
  /// Sum of the URDF's link masses (moving and welded to the world).
  double total_mass() const { return total_mass_; }
  /// Link names of the URDF (every link is a frame).
  const std::vector<std::string>& links() const { return links_; }
  bool has_link(const std::string& name) const;

  /// Sets each actuator's torque_limit: "urdf" (the spec's torque_limit, the URDF's effort by
  /// default) or "motor" (motor_torque_limit × gear_ratio). InputError for another choice or an
  /// actuator without a motor limit.
  void select_torque_limits(const std::string& which);

  /// A JSON summary (what `romopt inspect robot --json` prints).
  nlohmann::json summary() const;

  // filled by the parser
  double total_mass_ = 0;
  std::vector<std::string> links_;
};

/// Parses and validates a spec. `spec_file` and `urdf_file` only name the inputs in messages.
/// Throws InputError listing every problem found.
RobotSpec parse_robot_spec(const nlohmann::json& spec, const std::string& spec_file,
                           const std::string& urdf_text, const std::string& urdf_file);

/// Parses spec text (JSON) — convenience for embedded specs.
RobotSpec parse_robot_spec_text(const std::string& spec_text, const std::string& spec_file,
                                const std::string& urdf_text, const std::string& urdf_file);

/// Reads `spec_path` and the URDF it names (relative to the spec's folder).
RobotSpec load_robot_spec(const std::string& spec_path);

}  // namespace romopt::robot
