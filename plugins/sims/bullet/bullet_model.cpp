#include "bullet_model.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cassert>

namespace romopt::sim::bullet_internal {

using multibody::JointType;

btQuaternion to_bt_quaternion(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

LinkFrame link_frame(const multibody::Body& body) {
  LinkFrame f;
  f.mass = body.mass;
  f.c = body.com;
  const Eigen::Matrix3d I = 0.5 * (body.inertia_com + body.inertia_com.transpose());
  if (I.norm() == 0.0) return f;  // point mass (or massless virtual body): any axes
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  f.R = es.eigenvectors();
  if (f.R.determinant() < 0) f.R.col(2) = -f.R.col(2);
  f.inertia = es.eigenvalues().cwiseMax(0.0);
  // The axes are exact for a diagonal inertia (common in URDFs): keep the body axes then.
  const Eigen::Matrix3d off = I - Eigen::Matrix3d(I.diagonal().asDiagonal());
  if (off.norm() <= 1e-14 * I.norm()) {
    f.R.setIdentity();
    f.inertia = I.diagonal().cwiseMax(0.0);
  }
  return f;
}

btMultiBody* build_multibody(const multibody::Model& model, BodyMap& map) {
  const int nb = model.nbodies();
  map.floating = model.base == multibody::BaseType::kFloating;
  map.frames.resize(nb);
  for (int b = 0; b < nb; ++b) map.frames[b] = link_frame(model.bodies[b]);
  map.link_of_body.assign(nb, -1);
  for (int b = 0; b < nb; ++b) map.link_of_body[b] = map.floating ? b - 1 : b;
  map.link_of_v.assign(model.nv, -1);
  for (int k = 0; k < model.nv; ++k) {
    const int b = model.v_body[k];
    map.link_of_v[k] = model.bodies[b].type == JointType::kFreeFlyer ? -1 : map.link_of_body[b];
  }

  const int n_links = map.floating ? nb - 1 : nb;
  btMultiBody* mb = nullptr;
  if (map.floating) {
    assert(model.bodies[0].type == JointType::kFreeFlyer);
    const LinkFrame& f0 = map.frames[0];
    mb = new btMultiBody(n_links, f0.mass, to_bt(f0.inertia), /*fixedBase=*/false, /*canSleep=*/false);
  } else {
    mb = new btMultiBody(n_links, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true, /*canSleep=*/false);
  }
  for (int b = 0; b < nb; ++b) {
    const multibody::Body& body = model.bodies[b];
    if (body.type == JointType::kFreeFlyer) continue;
    const int link = map.link_of_body[b];
    const int parent_link = body.parent < 0 ? -1 : map.link_of_body[body.parent];
    const LinkFrame& f = map.frames[b];
    LinkFrame world;  // identity frame at the origin for a child of the world
    const LinkFrame& fp = body.parent < 0 ? world : map.frames[body.parent];
    const Eigen::Matrix3d rot_parent_to_this = f.R.transpose() * body.R_parent.transpose() * fp.R;
    const Eigen::Vector3d axis = f.R.transpose() * body.axis;
    const Eigen::Vector3d parent_com_to_pivot = fp.R.transpose() * (body.p_parent - fp.c);
    const Eigen::Vector3d pivot_to_com = f.R.transpose() * f.c;
    if (body.type == JointType::kRevolute) {
      mb->setupRevolute(link, f.mass, to_bt(f.inertia), parent_link, to_bt_quaternion(rot_parent_to_this), to_bt(axis),
                        to_bt(parent_com_to_pivot), to_bt(pivot_to_com), /*disableParentCollision=*/true);
    } else {
      mb->setupPrismatic(link, f.mass, to_bt(f.inertia), parent_link, to_bt_quaternion(rot_parent_to_this), to_bt(axis),
                         to_bt(parent_com_to_pivot), to_bt(pivot_to_com), /*disableParentCollision=*/true);
    }
  }
  mb->setLinearDamping(0.0);
  mb->setAngularDamping(0.0);
  mb->setUseGyroTerm(true);
  mb->setMaxCoordinateVelocity(1e6);
  mb->setMaxAppliedImpulse(1e9);
  mb->setHasSelfCollision(false);
  mb->setCanSleep(false);
  mb->finalizeMultiDof();
  return mb;
}

void set_multibody_state(btMultiBody& mb, const multibody::Model& model, const BodyMap& map, const Eigen::VectorXd& q,
                         const Eigen::VectorXd& v, btAlignedObjectArray<btQuaternion>& scratch_q,
                         btAlignedObjectArray<btVector3>& scratch_v) {
  for (int b = 0; b < model.nbodies(); ++b) {
    const multibody::Body& body = model.bodies[b];
    if (body.type == JointType::kFreeFlyer) {
      const Eigen::Quaterniond quat(q[body.idx_q + 6], q[body.idx_q + 3], q[body.idx_q + 4], q[body.idx_q + 5]);
      const Eigen::Matrix3d R = quat.normalized().toRotationMatrix();
      const LinkFrame& f = map.frames[b];
      const Eigen::Vector3d p = q.segment<3>(body.idx_q);
      const Eigen::Vector3d vlin = v.segment<3>(body.idx_v), w = v.segment<3>(body.idx_v + 3);
      // base link (Bullet) = base frame ∘ (R_p, c): world rotation R·R_p, the quaternion
      // composed so that its sign follows q's
      const Eigen::Quaterniond qb = quat.normalized() * Eigen::Quaterniond(f.R);
      mb.setBasePos(to_bt(p + R * f.c));
      mb.setWorldToBaseRot(btQuaternion(qb.x(), qb.y(), qb.z(), qb.w()).inverse());
      mb.setBaseOmega(to_bt(R * w));
      mb.setBaseVel(to_bt(R * (vlin + w.cross(f.c))));
    } else {
      const int link = map.link_of_body[b];
      mb.setJointPos(link, q[body.idx_q]);
      mb.setJointVel(link, v[body.idx_v]);
    }
  }
  mb.forwardKinematics(scratch_q, scratch_v);
  mb.updateCollisionObjectWorldTransforms(scratch_q, scratch_v);
}

void get_multibody_state(const btMultiBody& mb, const multibody::Model& model, const BodyMap& map, Eigen::VectorXd& q,
                         Eigen::VectorXd& v) {
  q.resize(model.nq);
  v.resize(model.nv);
  for (int b = 0; b < model.nbodies(); ++b) {
    const multibody::Body& body = model.bodies[b];
    if (body.type == JointType::kFreeFlyer) {
      const LinkFrame& f = map.frames[b];
      const btQuaternion qbt = mb.getWorldToBaseRot().inverse();  // base link → world
      const Eigen::Quaterniond qb(qbt.w(), qbt.x(), qbt.y(), qbt.z());
      Eigen::Quaterniond quat = qb * Eigen::Quaterniond(f.R).conjugate();
      quat.normalize();
      const Eigen::Matrix3d R = quat.toRotationMatrix();
      const Eigen::Vector3d w = R.transpose() * to_eigen(mb.getBaseOmega());
      const Eigen::Vector3d vcom = R.transpose() * to_eigen(mb.getBaseVel());
      q.segment<3>(body.idx_q) = to_eigen(mb.getBasePos()) - R * f.c;
      q[body.idx_q + 3] = quat.x();
      q[body.idx_q + 4] = quat.y();
      q[body.idx_q + 5] = quat.z();
      q[body.idx_q + 6] = quat.w();
      v.segment<3>(body.idx_v) = vcom - w.cross(f.c);
      v.segment<3>(body.idx_v + 3) = w;
    } else {
      const int link = map.link_of_body[b];
      q[body.idx_q] = mb.getJointPos(link);
      v[body.idx_v] = mb.getJointVel(link);
    }
  }
}

}  // namespace romopt::sim::bullet_internal
