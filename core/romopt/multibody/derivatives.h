#pragma once
// Exact first derivatives. Convention: a derivative with respect to q has nv columns (the
// tangent space); column k is d/dε f(q ⊕ ε e_k) at ε = 0 with ⊕ = integrate (right
// perturbation: for the floating base, e_0..2 move the base along its own axes, e_3..5 rotate
// it about its own axes). For fixed and planar bases this is the plain ∂f/∂q.
//
// Inverse/forward dynamics derivatives are analytical (world-frame recursion in the style of
// Carpentier & Mansard 2018); point and constraint derivatives are analytical too (the same
// rigid-subtree perturbation), the CoM's as their mass-weighted sum over the bodies' centres
// of mass (comDerivativesAutoDiff: the same by forward-mode automatic differentiation through the
// templated kinematics, a reference for tests). No finite differences.
#include <memory>

#include "romopt/multibody/constraints.h"

namespace romopt::multibody {

// ---- dynamics (analytical, templated) -----------------------------------------------------
/// ∂τ/∂q → data.dtau_dq, ∂τ/∂v → data.dtau_dv, ∂τ/∂a = M → data.M; also data.tau = rnea(q,v,a).
template <class S>
void rneaDerivatives(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v, VecIn<S> a);
/// v̇ = FD(q, v, τ) → data.ddq, ∂v̇/∂q → data.ddq_dq, ∂v̇/∂v → data.ddq_dv, ∂v̇/∂τ = M⁻¹ →
/// data.ddq_dtau. (For τ = B u + Jᵀλ: ∂v̇/∂u = M⁻¹B, ∂v̇/∂λ = M⁻¹Jᵀ, and the q-derivative of
/// Jᵀλ enters through constraintDerivatives().dJtlambda_dq: ∂v̇/∂q += M⁻¹ ∂(Jᵀλ)/∂q.)
template <class S>
void forwardDynamicsDerivatives(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v,
                                VecIn<S> tau);

// ---- kinematics and constraints (double) -------------------------------------------------
/// Workspace (one per thread, like Data): a Data<double> and an AD Data. Allocates on
/// construction only.
class DerivativeWorkspace {
 public:
  explicit DerivativeWorkspace(const Model& model);
  ~DerivativeWorkspace();
  DerivativeWorkspace(DerivativeWorkspace&&) noexcept;
  DerivativeWorkspace& operator=(DerivativeWorkspace&&) noexcept;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// For a point fixed in a frame: position p, velocity ṗ = J v and acceleration p̈ = J a + J̇ v,
/// with their derivatives (∂p/∂q = J; ∂ṗ/∂v = J; ∂p̈/∂a = J; ∂p̈/∂v = ∂(J̇v)/∂v).
/// With a = 0, p̈ = J̇ v.
struct PointDerivatives {
  Eigen::Vector3d p, pdot, pddot;
  Eigen::Matrix3Xd dp_dq;                    ///< = J
  Eigen::Matrix3Xd dpdot_dq, dpdot_dv;       ///< ∂(J v)/∂q, J
  Eigen::Matrix3Xd dpddot_dq, dpddot_dv;     ///< ∂(J a + J̇ v)/∂q, ∂(J̇ v)/∂v
};
void pointDerivatives(const Model& model, DerivativeWorkspace& ws, int frame,
                      const Eigen::Vector3d& point, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out);
/// The same for the centre of mass (analytical).
void comDerivatives(const Model& model, DerivativeWorkspace& ws, const Eigen::VectorXd& q,
                    const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out);
/// The same by forward-mode AD (the former implementation; equal to round-off, slower).
void comDerivativesAutoDiff(const Model& model, DerivativeWorkspace& ws, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out);

/// For a ConstraintSet: φ, J v, J a + J̇ v and Jᵀλ with their derivatives.
struct ConstraintDerivatives {
  Eigen::VectorXd phi, Jv, acc;         ///< φ, J v, J a + J̇ v
  Eigen::MatrixXd J;                    ///< ∂φ/∂q (m × nv)
  Eigen::MatrixXd dJv_dq;               ///< ∂(J v)/∂q (∂(J v)/∂v = J)
  Eigen::MatrixXd dacc_dq, dacc_dv;     ///< ∂(J a + J̇ v)/∂q, ∂(J̇ v)/∂v (∂acc/∂a = J)
  Eigen::MatrixXd dJtlambda_dq;         ///< ∂(J(q)ᵀ λ)/∂q (nv × nv)
};
void constraintDerivatives(const Model& model, DerivativeWorkspace& ws, const ConstraintSet& set,
                           const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                           const Eigen::VectorXd& a, const Eigen::VectorXd& lambda,
                           ConstraintDerivatives& out);

/// The position-level part of constraintDerivatives only: φ, J and ∂(J(q)ᵀλ)/∂q (out's other
/// members are left as they are). What the dynamics rows need, at a fraction of the cost.
void constraintForceDerivatives(const Model& model, DerivativeWorkspace& ws, const ConstraintSet& set,
                                const Eigen::VectorXd& q, const Eigen::VectorXd& lambda,
                                ConstraintDerivatives& out);

/// Derivatives of constrained forward dynamics (v̇, λ) = CFD(q, v, τ): differentiates the KKT
/// system (valid where J has full row rank; with redundant rows the λ derivatives are those of
/// the solution the LDLT picks). ∂/∂u = ∂/∂τ · B.
struct ConstrainedDynamicsDerivatives {
  Eigen::VectorXd ddq, lambda;
  Eigen::MatrixXd ddq_dq, ddq_dv, ddq_dtau;              ///< nv × nv
  Eigen::MatrixXd dlambda_dq, dlambda_dv, dlambda_dtau;  ///< m × nv
};
void constrainedForwardDynamicsDerivatives(const Model& model, Data<double>& data,
                                           const ConstraintSet& set,
                                           ConstraintData<double>& cdata, DerivativeWorkspace& ws,
                                           const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                           const Eigen::VectorXd& tau,
                                           ConstrainedDynamicsDerivatives& out);

}  // namespace romopt::multibody

#include "romopt/multibody/derivatives_impl.h"
