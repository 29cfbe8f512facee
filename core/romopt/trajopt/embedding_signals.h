#pragma once
// The robot signals a ROM embedding is a function of: y = Θe φe(s(q)).
//
// A ROM's embedding basis takes a vector s of named robot signals (the ROM file lists them under
// "embedding_signals"), in the order given:
//   "com_rel_stance_foot"  CoM − the stance foot's reference point (the mean of its contact
//                          points): x, y, z (3D) or x, z (planar base) — the LIP's y
//   "base_position"        the base frame's origin: x, y, z (3D) or x, z (planar)
//   "base_height"          the base frame's origin z
//   "joints"               every joint coordinate after the base, in q order
//   "q"                    all of q (fixed and planar bases only, where q̇ = v)
// Each signal is evaluated with its rate ṡ and acceleration s̈ = J_s v̇ + J̇_s v and their exact
// derivatives in the multibody tangent convention (∂/∂q has nv columns; multibody/derivatives.h).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "romopt/multibody/data.h"
#include "romopt/multibody/derivatives.h"
#include "romopt/robot/robot.h"

namespace romopt::trajopt {

/// s, ṡ, s̈ and their derivatives (k = size()).
struct SignalMotion {
  Eigen::VectorXd s, sd, sdd;                 ///< k
  Eigen::MatrixXd ds_dq;                      ///< k × nv (= ∂ṡ/∂v = ∂s̈/∂v̇)
  Eigen::MatrixXd dsd_dq;                     ///< k × nv
  Eigen::MatrixXd dsdd_dq, dsdd_dv;           ///< k × nv
};

class EmbeddingSignals {
 public:
  /// `stance_foot`: index into the robot spec's feet. Throws InputError (naming `where`) for an
  /// unknown signal or one the robot's base type does not allow.
  EmbeddingSignals(const robot::Robot& robot, std::vector<std::string> signals, int stance_foot,
                   const std::string& where = "embedding_signals");
  /// The mirrored signals (paper Appendix B): s_m(q) = s(M q) with M the robot's mirror map, so a
  /// ROM fitted for support on `stance_foot` serves the other foot (same Θ, same dynamics);
  /// derivatives chain through the mirror's signed permutations.
  EmbeddingSignals mirrored() const;
  int size() const { return size_; }
  const std::vector<std::string>& signals() const { return signals_; }
  /// A readable name per entry ("com_rel_stance_foot.x", "joints.hip_roll_left", ...).
  const std::vector<std::string>& names() const { return names_; }
  int stance_foot() const { return stance_foot_; }

  /// s(q) only.
  Eigen::VectorXd values(const Eigen::VectorXd& q) const;
  /// s and ṡ at (q, v) without derivatives (a constraint evaluation's cheap path); q must have a
  /// unit quaternion.
  void velocities(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& s, Eigen::VectorXd& sd) const;
  /// Everything at (q, v, v̇); q must have a unit quaternion.
  void motion(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& vd,
              SignalMotion& out) const;

  /// The signals names the paper's LIP-based Cassie and five-link embeddings use:
  /// com_rel_stance_foot, then (floating base) base_height and joints, or (planar) q.
  static std::vector<std::string> paper_signals(const robot::Robot& robot);

 private:
  enum class Kind { kComRelFoot, kBasePosition, kBaseHeight, kJoints, kQ };
  struct Entry {
    Kind kind;
    int offset, size;
  };
  const robot::Robot& robot_;
  std::vector<std::string> signals_, names_;
  std::vector<Entry> entries_;
  std::vector<int> axes_;  // world axes of a 3D point used (x, y, z or x, z)
  int stance_foot_, foot_frame_ = -1, base_frame_ = -1;
  bool mirrored_ = false;
  Eigen::Vector3d foot_point_ = Eigen::Vector3d::Zero();
  int size_ = 0;
  mutable multibody::DerivativeWorkspace ws_;
  mutable multibody::PointDerivatives com_, foot_, base_;
  mutable multibody::Data<double> data_;
};

}  // namespace romopt::trajopt
