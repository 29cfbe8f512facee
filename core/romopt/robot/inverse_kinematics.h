#pragma once
// Inverse kinematics: a pose q from targets on frame points, frame orientations and axes and the
// centre of mass, with constraints (weight kHard: loop closures, feet on the ground, ...) held.
//
// Method: bounded nonlinear least squares with Ceres (Levenberg–Marquardt, bounds = joint
// limits; derivatives by ceres::Jet automatic differentiation through the templated multibody
// kinematics), the constraints as residuals weighted by `penalty_weight`; then Gauss–Newton
// steps on the equality-constrained problem (KKT of the linearized targets and constraints)
// until every constraint holds to `constraint_tolerance`. q is parameterized by a tangent
// displacement q = q0 ⊕ δ (quaternion manifold of the floating base respected).
#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "romopt/multibody/model.h"

namespace romopt::robot {

class Robot;

/// Weight of a target that must hold exactly (a constraint).
inline constexpr double kHard = std::numeric_limits<double>::infinity();
using Axes = std::array<bool, 3>;
inline constexpr Axes kXYZ = {true, true, true};

struct IkOptions {
  int max_iterations = 200;             ///< Ceres iterations
  int max_refine_iterations = 30;       ///< constrained Gauss–Newton iterations
  double penalty_weight = 1e4;          ///< weight of the constraints in the Ceres phase
  double constraint_tolerance = 1e-11;  ///< max |constraint residual| accepted
};

struct IkResult {
  Eigen::VectorXd q;
  bool success = false;             ///< constraints within tolerance and q within bounds
  double constraint_violation = 0;  ///< max |constraint residual|
  double target_cost = 0;           ///< ½ Σ weight · residual² over the soft targets
  bool within_bounds = true;
  int ceres_iterations = 0, refine_iterations = 0;
  std::string message;
};

class InverseKinematics {
 public:
  /// `lower`/`upper`: nq bounds (the floating base's entries are ignored).
  InverseKinematics(const multibody::Model& model, Eigen::VectorXd lower, Eigen::VectorXd upper,
                    IkOptions options = {});
  /// The robot's model and joint limits.
  explicit InverseKinematics(const Robot& robot, IkOptions options = {});

  /// World position of `point` (in `frame`) = target on the selected world axes.
  void add_point_position(int frame, const Eigen::Vector3d& point, const Eigen::Vector3d& target,
                          Axes axes, double weight);
  /// Frame orientation = R_target. Residual: the rotation vector components of R_targetᵀ R
  /// (small-angle form ½ vee(Rtᵀ R − Rᵀ Rt)) on the selected axes.
  void add_frame_orientation(int frame, const Eigen::Matrix3d& R_target, Axes axes, double weight);
  /// (R_frame · axis) · world_direction = value (e.g. a foot's lateral axis horizontal).
  void add_frame_axis(int frame, const Eigen::Vector3d& axis, const Eigen::Vector3d& world_direction,
                      double value, double weight);
  /// Centre of mass = target on the selected axes.
  void add_com_position(const Eigen::Vector3d& target, Axes axes, double weight);
  /// CoM − mean of the points' world positions = offset on the selected axes.
  void add_com_over_points(const std::vector<std::pair<int, Eigen::Vector3d>>& points, Axes axes,
                           double weight, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());
  /// ‖p_a − p_b‖ = distance (a loop closure).
  void add_distance(int frame_a, const Eigen::Vector3d& point_a, int frame_b,
                    const Eigen::Vector3d& point_b, double distance, double weight);
  /// Posture regularization: weights (nv) on (q ⊖ q_ref) per velocity coordinate.
  void add_posture(const Eigen::VectorXd& q_ref, const Eigen::VectorXd& weights);

  /// Solves from q0 (clamped into the bounds first).
  IkResult solve(const Eigen::VectorXd& q0) const;

  int num_constraints() const;

  // Internals, public for the residual functor.
  enum class Kind { kPoint, kOrientation, kAxis, kCom, kComOverPoints, kDistance, kPosture };
  struct Term {
    Kind kind = Kind::kPoint;
    int frame = -1, frame_b = -1;
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero(), target = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Axes axes = kXYZ;
    double value = 0;
    double weight = 1;
    std::vector<std::pair<int, Eigen::Vector3d>> points;
    Eigen::VectorXd q_ref, w_posture;
    int dim() const;
    bool hard() const { return weight == kHard; }
  };
  const multibody::Model& model() const { return model_; }
  const std::vector<Term>& terms() const { return terms_; }

 private:
  void check_frame(int frame) const;
  const multibody::Model& model_;
  Eigen::VectorXd lower_, upper_;
  IkOptions options_;
  std::vector<Term> terms_;
};

}  // namespace romopt::robot
