#include "distance_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

namespace romopt::sim::bullet_internal {

DistanceConstraint::DistanceConstraint(btMultiBody* body, int link_a, const btVector3& point_a, int link_b,
                                       const btVector3& point_b, btScalar distance)
    : btMultiBodyConstraint(body, nullptr, link_a, -1, 1, /*isUnilateral=*/false, MULTIBODY_CONSTRAINT_POINT_TO_POINT),
      link_b_(link_b),
      point_a_(point_a),
      point_b_(point_b),
      distance_(distance) {
  finalizeMultiDof();
}

void DistanceConstraint::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  m_numDofsFinalized = m_jacSizeBoth;
  jac_a_.assign(m_jacSizeA, 0.0);
  jac_b_.assign(m_jacSizeA, 0.0);
}

int DistanceConstraint::getIslandIdA() const {
  // Bullet solves a multibody constraint with the island of its bodies' colliders (and drops it
  // when there is none); every collider of one multibody is in the same island, so any will do.
  const btMultiBodyLinkCollider* col =
      m_linkA < 0 ? m_bodyA->getBaseCollider() : m_bodyA->getLink(m_linkA).m_collider;
  if (!col && m_bodyA->getBaseCollider()) col = m_bodyA->getBaseCollider();
  for (int i = 0; !col && i < m_bodyA->getNumLinks(); ++i) col = m_bodyA->getLink(i).m_collider;
  return col ? col->getIslandTag() : -1;
}

int DistanceConstraint::getIslandIdB() const { return getIslandIdA(); }

btScalar DistanceConstraint::error() const {
  const btVector3 pa = m_bodyA->localPosToWorld(m_linkA, point_a_);
  const btVector3 pb = m_bodyA->localPosToWorld(link_b_, point_b_);
  return (pa - pb).length() - distance_;
}

void DistanceConstraint::createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                                              const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  const btVector3 pa = m_bodyA->localPosToWorld(m_linkA, point_a_);
  const btVector3 pb = m_bodyA->localPosToWorld(link_b_, point_b_);
  const btVector3 d = pa - pb;
  const btScalar len = d.length();
  if (len < SIMD_EPSILON) return;  // direction undefined (never for a rod of positive length)
  const btVector3 n = d / len;
  const btVector3 zero(0, 0, 0);
  m_bodyA->fillConstraintJacobianMultiDof(m_linkA, pa, zero, n, jac_a_.data(), scratch_r_, scratch_v_, scratch_m_);
  m_bodyA->fillConstraintJacobianMultiDof(link_b_, pb, zero, n, jac_b_.data(), scratch_r_, scratch_v_, scratch_m_);
  btScalar* jac = jacobianA(0);
  for (int i = 0; i < m_jacSizeA; ++i) jac[i] = jac_a_[i] - jac_b_[i];

  btMultiBodySolverConstraint& row = rows.expandNonInitializing();
  row.m_orgConstraint = this;
  row.m_orgDofIndex = 0;
  row.m_solverBodyIdA = data.m_fixedBodyId;
  row.m_solverBodyIdB = data.m_fixedBodyId;
  row.m_relpos1CrossNormal.setZero();
  row.m_contactNormal1.setZero();
  row.m_relpos2CrossNormal.setZero();
  row.m_contactNormal2.setZero();
  row.m_angularComponentA.setZero();
  row.m_angularComponentB.setZero();
  // posError = len − distance: the solver drives the separation rate to −erp · posError / dt
  fillMultiBodyConstraint(row, data, jac, nullptr, zero, n, pa, pb, len - distance_, info, -m_maxAppliedImpulse,
                          m_maxAppliedImpulse);
  // fillMultiBodyConstraint set the normals for a rigid body B from n; there is none
  row.m_contactNormal2.setZero();
  row.m_relpos2CrossNormal.setZero();
  row.m_angularComponentB.setZero();
}

}  // namespace romopt::sim::bullet_internal
