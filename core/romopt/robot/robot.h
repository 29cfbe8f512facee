#pragma once
// The Robot interface (plugin kind "robot"): a robot spec and the multibody model built from it.
//
// Generic code lives here so that a robot plugin is small: it hands its URDF text and spec text
// to SpecRobot (and applies its own options to the spec before the model is built).
//
//   auto robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie",
//                    {{"torque_limits", "motor"}});
//   const auto& model = robot->model();            // multibody::Model, armature and damping set
//   multibody::Data<double> data(model);
//   Eigen::VectorXd q = robot->standing_pose();    // IK: feet flat, loop closures held
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "romopt/multibody/constraints.h"
#include "romopt/multibody/model.h"
#include "romopt/robot/inverse_kinematics.h"
#include "romopt/robot/robot_spec.h"

namespace romopt::robot {

class Robot {
 public:
  /// Plugins built against another version of this class are refused: bump "robot"'s version in
  /// romopt::plugin::kInterfaces (romopt/plugin/abi.h) on any incompatible change to it.
  static constexpr const char* kKind = "robot";
  virtual ~Robot();

  virtual const RobotSpec& spec() const = 0;
  /// The dynamics model: the URDF with the spec's base type, armature (rotor × gear²) and damping.
  virtual const multibody::Model& model() const = 0;

  /// A standing pose (q) with the base frame's origin `pelvis_height` above the ground, both
  /// stance feet flat on the ground (z = 0), the CoM over the middle of the contact points and
  /// every loop closure held (to 1e-9 or better). Throws StudyError when the IK fails.
  virtual Eigen::VectorXd standing_pose(double pelvis_height) const;
  /// The standing pose at the spec's (or the plugin option's) nominal pelvis height; cached.
  Eigen::VectorXd standing_pose() const;

  int nq() const { return spec().nq; }
  int nv() const { return spec().nv; }
  int nu() const { return spec().nu; }
  const Eigen::MatrixXd& B() const { return spec().B; }

  /// Left/right mirror of a configuration, velocity (or acceleration) and input.
  Eigen::VectorXd mirror_q(const Eigen::VectorXd& q) const { return spec().mirror_q.apply(q); }
  Eigen::VectorXd mirror_v(const Eigen::VectorXd& v) const { return spec().mirror_v.apply(v); }
  Eigen::VectorXd mirror_u(const Eigen::VectorXd& u) const { return spec().mirror_u.apply(u); }

  /// A named pose of the spec (InputError listing the names when absent).
  Eigen::VectorXd pose(const std::string& name) const;

  /// Constraint sets for the multibody library. Contact rows: per point of each given foot, the
  /// world x, y, z rows (x, z for a planar base), anchored at the point's position in `q_anchor`
  /// (or the world origin when q_anchor is empty); then, with loops, the loop closures.
  multibody::ConstraintSet contact_constraints(const std::vector<int>& feet, bool with_loop_closures = true,
                                               const Eigen::VectorXd& q_anchor = Eigen::VectorXd()) const;
  multibody::ConstraintSet loop_closure_constraints() const;
  /// Frame id (in model()) of each contact point, in spec().contact_points() order.
  std::vector<int> contact_frame_ids() const;

 private:
  mutable std::shared_ptr<const Eigen::VectorXd> standing_cache_;
};

/// The IK behind Robot::standing_pose, with its diagnostics (does not throw when it fails).
IkResult solve_standing_pose(const Robot& robot, double pelvis_height, const IkOptions& options = {});

/// A floating-base robot standing on an inclined plane through the world origin whose normal is
/// `ground_rotation`·e_z (`ground_rotation`: ground frame → world): the feet flat on the plane
/// (every contact point on it, each foot's flat axis in it), the pelvis upright (identity
/// orientation) at `pelvis_height` above the origin, and the CoM vertically above the support's
/// centre — a statically balanced pose, unlike the flat pose turned with the ground. World
/// coordinates. For the identity it is solve_standing_pose. InputError for other base types
/// unless the rotation is the identity.
IkResult solve_standing_pose(const Robot& robot, double pelvis_height, const Eigen::Matrix3d& ground_rotation,
                             const IkOptions& options = {});

/// Builds the multibody model a spec describes (base type, armature, damping).
multibody::Model build_model(const RobotSpec& spec);

/// The generic robot: a parsed spec and its model.
class SpecRobot : public Robot {
 public:
  explicit SpecRobot(RobotSpec spec);
  /// With a model built elsewhere (e.g. symmetrize()'s); InputError when its dimensions or
  /// joint coordinates differ from the spec's.
  SpecRobot(RobotSpec spec, multibody::Model model);
  const RobotSpec& spec() const override { return spec_; }
  const multibody::Model& model() const override { return model_; }

 private:
  RobotSpec spec_;
  multibody::Model model_;
};

}  // namespace romopt::robot
