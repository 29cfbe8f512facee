#pragma once
// Forward kinematics, frames, points, Jacobians, centre of mass, configuration-space
// operations. All templated on the scalar S (double, Eigen::AutoDiffScalar, ceres::Jet).
//
// Usage: forwardKinematics(model, data, q[, v[, a]]) first; the frame/point/CoM queries below
// then read `data`. With v given, data.oa holds the BIAS acceleration (v̇ = 0) unless a is
// given too; the *JdotV functions need forwardKinematics(q, v) (no a).
#include <type_traits>

#include "romopt/multibody/data.h"
#include "romopt/multibody/model.h"

namespace romopt::multibody {

/// A non-deduced reference to a scalar-S vector (S comes from Data<S>).
template <class S>
using VecIn = const std::type_identity_t<Eigen::Ref<const VectorX<S>>>&;

/// A pose: rotation and position in the world.
template <class S>
struct Pose {
  Matrix3<S> R;
  Vector3<S> p;
};

// ---- forward kinematics ------------------------------------------------------------------
/// Placements data.oR/op and world joint motion subspaces data.J.
template <class S> void forwardKinematics(const Model& model, Data<S>& data, VecIn<S> q);
/// ... plus spatial velocities data.ov and bias accelerations data.oa (v̇ = 0).
template <class S>
void forwardKinematics(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v);
/// ... with accelerations data.oa for v̇ = a.
template <class S>
void forwardKinematics(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v, VecIn<S> a);

// ---- frames and points (after forwardKinematics) -----------------------------------------
template <class S> Pose<S> framePose(const Model& model, const Data<S>& data, int frame);
/// World position of the point `point` (frame coordinates) fixed in `frame`.
template <class S>
Vector3<S> pointPosition(const Model& model, const Data<S>& data, int frame,
                         const Vector3<S>& point);
/// World linear velocity of that point (needs forwardKinematics with v).
template <class S>
Vector3<S> pointVelocity(const Model& model, const Data<S>& data, int frame,
                         const Vector3<S>& point);
/// World classical acceleration of that point; after forwardKinematics(q, v) this is J̇·v.
template <class S>
Vector3<S> pointAcceleration(const Model& model, const Data<S>& data, int frame,
                             const Vector3<S>& point);
template <class S>
Vector3<S> pointJdotV(const Model& model, const Data<S>& data, int frame,
                      const Vector3<S>& point) {
  return pointAcceleration(model, data, frame, point);
}
/// Frame spatial velocity, world-aligned at the frame origin: [linear (3); angular (3)].
template <class S>
Vector6<S> frameVelocity(const Model& model, const Data<S>& data, int frame);
/// World-aligned linear Jacobian (3 × nv) of the point; J must be 3 × nv.
template <class S>
void pointJacobian(const Model& model, const Data<S>& data, int frame, const Vector3<S>& point,
                   Eigen::Ref<Matrix3X<S>> J);
/// World-aligned frame Jacobian (6 × nv, [linear at the frame origin; angular]).
template <class S>
void frameJacobian(const Model& model, const Data<S>& data, int frame,
                   Eigen::Ref<Matrix6X<S>> J);

// ---- centre of mass (after forwardKinematics) --------------------------------------------
/// Centre of mass (also stored in data.com; fills data.mc / data.hc).
template <class S> Vector3<S> centerOfMass(const Model& model, Data<S>& data);
/// CoM velocity (needs v).
template <class S> Vector3<S> centerOfMassVelocity(const Model& model, Data<S>& data);
/// CoM Jacobian 3 × nv (stored in data.Jcom and returned).
template <class S> const Matrix3X<S>& centerOfMassJacobian(const Model& model, Data<S>& data);
/// CoM J̇·v (needs forwardKinematics(q, v)); with a given, the CoM acceleration.
template <class S> Vector3<S> centerOfMassAcceleration(const Model& model, const Data<S>& data);
template <class S> Vector3<S> centerOfMassJdotV(const Model& model, const Data<S>& data) {
  return centerOfMassAcceleration(model, data);
}

// ---- configuration space ---------------------------------------------------------------
/// q ⊕ v·dt: p + R v_lin dt, quat ⊗ exp(ω dt) for the floating base (the body-frame
/// velocity held constant; NOT the SE(3) exponential, equal to it to first order), q + v dt else.
template <class S>
VectorX<S> integrate(const Model& model, VecIn<S> q, VecIn<S> v, const S& dt);
/// q1 ⊖ q0: the v with integrate(q0, v, 1) = q1 (shortest rotation).
template <class S> VectorX<S> difference(const Model& model, VecIn<S> q0, VecIn<S> q1);
/// q̇ = N(q) v (quaternion rate ½ quat ⊗ (ω, 0), position rate R v_lin).
template <class S> VectorX<S> configurationRate(const Model& model, VecIn<S> q, VecIn<S> v);
/// The nq × nv matrix N(q).
template <class S> MatrixX<S> configurationRateMatrix(const Model& model, VecIn<S> q);
/// Normalize the base quaternion in place.
template <class S> void normalize(const Model& model, Eigen::Ref<VectorX<S>> q);

/// Kinetic and potential energy (after forwardKinematics(q, v)); armature contributes
/// ½ Σ armature q̇².
template <class S> S kineticEnergy(const Model& model, Data<S>& data, VecIn<S> v);
template <class S> S potentialEnergy(const Model& model, Data<S>& data);

}  // namespace romopt::multibody

#include "romopt/multibody/kinematics_impl.h"
