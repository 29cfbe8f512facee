#pragma once
// Configuration-space maps that a transcription over q (not over the tangent space) needs, with
// their exact derivatives, for the three base types of multibody::Model.
//
// Everything is a function of the raw decision vector q: model quantities are evaluated at
// q̂ = normalize(q) (the base quaternion scaled to unit length), so that a function F of the
// model has the coordinate Jacobian
//     ∂F(q̂(q))/∂q = (∂F/∂δ) · T(q),      T = tangent_map(q)  (nv × nq),
// where ∂F/∂δ is the multibody library's tangent derivative (right perturbation q ⊕ δ).
// For planar and fixed bases q̂ = q and T = I.
//
// Floating base (q = [p, x, y, z, w, joints], v = [v_lin (base frame), ω (base frame), joints]):
//   rate:                q̇ = N(q) v = [R(q̂) v_lin; ½ G(q) ω; v_joints]   (G: the 4×3 quaternion
//                        product matrix, quat ⊗ (ω, 0) = G(quat) ω; linear in the raw q)
//   velocity_from_rate:  its left inverse, v = [R(q̂)ᵀ ṗ; 2 G(q)ᵀ q̇_quat / |quat|²; q̇_joints]
//                        (drops the radial component of q̇_quat).
#include <Eigen/Core>

#include "romopt/multibody/model.h"

namespace romopt::trajopt {

class ConfigurationMap {
 public:
  explicit ConfigurationMap(const multibody::Model& model);
  int nq() const { return nq_; }
  int nv() const { return nv_; }
  bool floating() const { return floating_; }

  /// q with a unit base quaternion.
  Eigen::VectorXd normalized(const Eigen::VectorXd& q) const;
  /// T(q), nv × nq (see the file comment).
  void tangent_map(const Eigen::VectorXd& q, Eigen::MatrixXd& T) const;

  /// out = D · T(q) for D with nv columns (out: D.rows() × nq), using T's block structure.
  void apply_tangent_map(const Eigen::VectorXd& q, const Eigen::MatrixXd& D, Eigen::Ref<Eigen::MatrixXd> out) const;

  /// q̇ = N(q) v, with ∂q̇/∂q (nq × nq) and ∂q̇/∂v (nq × nv) when the pointers are given.
  void rate(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& qdot,
            Eigen::MatrixXd* dq = nullptr, Eigen::MatrixXd* dv = nullptr) const;
  /// v from q̇ (the left inverse of rate), with ∂v/∂q (nv × nq) and ∂v/∂q̇ (nv × nq).
  void velocity_from_rate(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, Eigen::VectorXd& v,
                          Eigen::MatrixXd* dq = nullptr, Eigen::MatrixXd* dqdot = nullptr) const;

 private:
  int nq_, nv_;
  bool floating_;
};

}  // namespace romopt::trajopt
