#pragma once
// Holonomic constraints φ(q) = 0: contact points (3D, or selected world axes, e.g. x/z for a
// planar model) and point-to-point distances (loop closures ‖p_a − p_b‖ = d), with φ, J = ∂φ/∂q
// (tangent, m × nv), J̇·v, and constrained forward dynamics
//   [M −Jᵀ; J 0] [v̇; λ] = [τ − h; −J̇ v]   (M v̇ + h = τ + Jᵀ λ).
// Rows: the contacts in order (their selected axes x, y, z in order), then the distances.
#include <array>
#include <vector>

#include "romopt/multibody/dynamics.h"

namespace romopt::multibody {

/// A point fixed in `frame` held at a world anchor: φ = p(q) − anchor on the selected axes.
struct PointContact {
  int frame = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< in frame coordinates
  std::array<bool, 3> axes = {true, true, true};     ///< world x, y, z rows
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  ///< world target (only φ uses it)
  int dim() const { return int(axes[0]) + int(axes[1]) + int(axes[2]); }
  /// x/z rows only (planar models).
  static PointContact planar(int frame, const Eigen::Vector3d& point) {
    return {frame, point, {true, false, true}, Eigen::Vector3d::Zero()};
  }
};

/// φ = ‖p_a − p_b‖ − distance.
struct DistanceConstraint {
  int frame_a = -1;
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();
  int frame_b = -1;
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();
  double distance = 0.0;
};

struct ConstraintSet {
  std::vector<PointContact> contacts;
  std::vector<DistanceConstraint> distances;
  int dim() const {
    int m = 0;
    for (const auto& c : contacts) m += c.dim();
    return m + static_cast<int>(distances.size());
  }
};

/// Workspace and results for one ConstraintSet (sized by the constructor).
template <class S>
struct ConstraintData {
  ConstraintData(const Model& model, const ConstraintSet& set);
  int m = 0;
  VectorX<S> phi;      ///< φ(q)
  MatrixX<S> J;        ///< m × nv
  VectorX<S> Jdotv;    ///< J̇ v
  VectorX<S> lambda;   ///< constrained FD multipliers
  VectorX<S> ddq;      ///< constrained FD accelerations
  // workspace
  MatrixX<S> MinvJt;   ///< M⁻¹ Jᵀ (nv × m)
  MatrixX<S> A;        ///< J M⁻¹ Jᵀ (m × m)
  Eigen::LDLT<MatrixX<S>> ldlt;
  VectorX<S> rhs, tmp;
  Matrix3X<S> Jp, Jq;  ///< 3 × nv scratch
  int rank = 0;        ///< rank of J found by the last constrained FD
};

/// φ(q), J(q), and with v, J̇ v (runs forward kinematics; without v Jdotv is left unchanged).
template <class S>
void computeConstraints(const Model& model, Data<S>& data, const ConstraintSet& set,
                        ConstraintData<S>& cdata, VecIn<S> q);
template <class S>
void computeConstraints(const Model& model, Data<S>& data, const ConstraintSet& set,
                        ConstraintData<S>& cdata, VecIn<S> q, VecIn<S> v);

/// Constrained forward dynamics: cdata.ddq, cdata.lambda (and data.M, data.llt, data.nle,
/// cdata.J, cdata.Jdotv, cdata.phi). Solved through the Schur complement A = J M⁻¹ Jᵀ with a
/// pivoted LDLT: pivots below 1e-10·max pivot are treated as zero (redundant rows), their
/// multiplier components set so that λ is a solution with those components zero; v̇ is unique.
/// cdata.rank = the number of pivots kept.
template <class S>
void constrainedForwardDynamics(const Model& model, Data<S>& data, const ConstraintSet& set,
                                ConstraintData<S>& cdata, VecIn<S> q, VecIn<S> v, VecIn<S> tau);

}  // namespace romopt::multibody

#include "romopt/multibody/constraints_impl.h"
