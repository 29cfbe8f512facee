#pragma once
// Per-thread workspace of the multibody algorithms. All storage is allocated by the
// constructor; the algorithms do not allocate (except the AD-based derivative helpers on their
// first call, which create their own AD workspace once).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "romopt/multibody/model.h"

namespace romopt::multibody {

template <class S> using Vector3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Vector6 = Eigen::Matrix<S, 6, 1>;
template <class S> using Matrix3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Matrix6 = Eigen::Matrix<S, 6, 6>;
template <class S> using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S> using MatrixX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S> using Matrix3X = Eigen::Matrix<S, 3, Eigen::Dynamic>;
template <class S> using Matrix6X = Eigen::Matrix<S, 6, Eigen::Dynamic>;

/// Spatial vectors are [linear; angular], expressed in the WORLD frame at the world origin
/// (Pinocchio's "oV" convention): a motion (v, ω) is the velocity of the body point that
/// coincides with the world origin and the angular velocity.
template <class S>
struct Data {
  explicit Data(const Model& model);

  // --- forward kinematics (forwardKinematics) ---
  std::vector<Matrix3<S>> oR;   ///< body rotation in world
  std::vector<Vector3<S>> op;   ///< body origin in world
  Matrix6X<S> J;                ///< 6 × nv world joint motion subspaces ("joint Jacobian")
  std::vector<Vector6<S>> ov;   ///< body spatial velocity (world)
  std::vector<Vector6<S>> oa;   ///< body spatial acceleration (world, WITHOUT gravity)

  // --- dynamics ---
  MatrixX<S> M;                 ///< mass matrix (full, symmetric; armature included)
  VectorX<S> tau;               ///< rnea output
  VectorX<S> nle;               ///< bias h(q, v)
  VectorX<S> ddq;               ///< forward dynamics output
  Eigen::LLT<MatrixX<S>> llt;   ///< Cholesky of M after forwardDynamics / constrained FD

  // --- composite quantities (world) ---
  std::vector<S> mc;            ///< subtree mass
  std::vector<Vector3<S>> hc;   ///< subtree first moment Σ m c (world)
  std::vector<Matrix3<S>> Ic;   ///< subtree rotational inertia about the world origin
  std::vector<Vector6<S>> f;    ///< body / subtree force (world)

  // --- centre of mass ---
  Vector3<S> com;
  Matrix3X<S> Jcom;

  // --- derivatives workspace (rneaDerivatives) ---
  std::vector<Matrix6<S>> Bc;   ///< subtree sum of inertia variations
  std::vector<Vector6<S>> hm;   ///< subtree momentum (world)
  MatrixX<S> dtau_dq, dtau_dv;  ///< rneaDerivatives outputs (dtau_da = M)
  MatrixX<S> ddq_dq, ddq_dv, ddq_dtau;  ///< forwardDynamicsDerivatives outputs
  Matrix6X<S> P, Q;             ///< per velocity column: Yc S, D S
  Matrix6X<S> colq, colv;       ///< per column ancestor terms
  Matrix3X<S> Jtmp;             ///< scratch 3 × nv
};

}  // namespace romopt::multibody

#include "romopt/multibody/data_impl.h"
