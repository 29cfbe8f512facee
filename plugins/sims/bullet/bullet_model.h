#pragma once
// Building a Bullet btMultiBody from romopt's multibody::Model, and converting states.
//
// Frames. Bullet places every link frame at the link's centre of mass with its axes along the
// principal axes of inertia (the inertia is a diagonal vector). romopt's body frame is the joint
// frame. So each body gets a Bullet link frame L = F ∘ (R_p, c): c the centre of mass and R_p the
// principal axes (right-handed), both in the body frame F. Joint axes, pivot offsets and the
// zero-configuration rotations are expressed in those frames:
//   rotParentToThis    = R_p,bᵀ · R_parentᵀ · R_p,parent   (maps parent-link to this-link coordinates)
//   jointAxis          = R_p,bᵀ · axis
//   parentComToPivot   = R_p,parentᵀ · (p_parent − c_parent)
//   pivotToThisCom     = R_p,bᵀ · c_b
// Floating base: Bullet's base is body 0; its position is that of the centre of mass and its
// velocities are world-frame (ω first, then v of the centre of mass); romopt's are the base-frame
// velocities of the base frame's origin. Planar and fixed bases: a fixed Bullet base at the world
// origin and one Bullet link per romopt body (the planar base's x and z sliders are romopt's own
// massless virtual bodies).
#include <Eigen/Core>
#include <vector>

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "romopt/multibody/model.h"

namespace romopt::sim::bullet_internal {

inline btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d to_eigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btQuaternion to_bt_quaternion(const Eigen::Matrix3d& R);

/// The Bullet link frame of one body (see above) and its principal inertia.
struct LinkFrame {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< principal axes in the body frame
  Eigen::Vector3d c = Eigen::Vector3d::Zero();      ///< centre of mass in the body frame
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();///< principal moments, kg·m²
  double mass = 0.0;
};
LinkFrame link_frame(const multibody::Body& body);

struct BodyMap {
  bool floating = false;
  std::vector<LinkFrame> frames;  ///< per model body
  std::vector<int> link_of_body;  ///< Bullet link index of each model body (-1: Bullet's base)
  std::vector<int> link_of_v;     ///< Bullet link moved by each velocity index (-1: base)
  /// A point given in a body's frame, in Bullet link-local coordinates.
  btVector3 link_point(int body, const Eigen::Vector3d& p_body) const {
    const LinkFrame& f = frames[body];
    return to_bt(f.R.transpose() * (p_body - f.c));
  }
};

/// Builds (and finalizes) the multibody: masses, principal inertias, joint frames and axes. No
/// damping of Bullet's own (linear/angular damping 0), no velocity clamp, no sleeping.
btMultiBody* build_multibody(const multibody::Model& model, BodyMap& map);

/// romopt (q, v) → Bullet state (positions, velocities, cached transforms, colliders).
void set_multibody_state(btMultiBody& mb, const multibody::Model& model, const BodyMap& map,
                         const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                         btAlignedObjectArray<btQuaternion>& scratch_q, btAlignedObjectArray<btVector3>& scratch_v);
/// Bullet state → romopt (q, v). The quaternion's sign follows Bullet's (continuous) one.
void get_multibody_state(const btMultiBody& mb, const multibody::Model& model, const BodyMap& map,
                         Eigen::VectorXd& q, Eigen::VectorXd& v);

}  // namespace romopt::sim::bullet_internal
