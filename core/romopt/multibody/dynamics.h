#pragma once
// Mass matrix (CRBA), bias forces and inverse dynamics (RNEA), forward dynamics (M⁻¹ by LLT).
// M(q) v̇ + h(q, v) = τ; h = Coriolis/centrifugal + gravity + damping·q̇; armature in diag(M).
// Each function runs forward kinematics itself.
#include "romopt/multibody/kinematics.h"

namespace romopt::multibody {

/// M(q), full symmetric (data.M, returned).
template <class S> const MatrixX<S>& crba(const Model& model, Data<S>& data, VecIn<S> q);
/// τ = M(q) a + h(q, v) (data.tau, returned).
template <class S>
const VectorX<S>& rnea(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v, VecIn<S> a);
/// h(q, v) (data.nle, returned).
template <class S>
const VectorX<S>& bias(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v);
/// Generalized gravity g(q) (h at v = 0, no damping) (data.nle, returned).
template <class S> const VectorX<S>& gravity(const Model& model, Data<S>& data, VecIn<S> q);
/// v̇ = M⁻¹ (τ − h) (data.ddq, returned); leaves M in data.M, its Cholesky in data.llt and h in
/// data.nle.
template <class S>
const VectorX<S>& forwardDynamics(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v,
                                  VecIn<S> tau);

}  // namespace romopt::multibody

#include "romopt/multibody/dynamics_impl.h"
