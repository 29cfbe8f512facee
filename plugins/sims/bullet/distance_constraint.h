#pragma once
// A rod between two points of one multibody: ‖p_a − p_b‖ = distance (the achilles loop closure).
//
// One bilateral row, J = nᵀ (J_a − J_b) with n the unit vector from p_b to p_a, Baumgarte drift
// correction through the solver's ERP. Why not btMultiBodyPoint2Point: it pins the two points
// together (three rows, zero length), it cannot hold a rod of 0.5012 m. Why the combined Jacobian
// in body A's slot (and no body B): Bullet's effective-mass estimate for a row whose two bodies
// are the same multibody leaves out the cross term J_a M⁻¹ J_bᵀ, which slows the iterative solver
// (or over-relaxes it); with one Jacobian the row's diagonal is exact.
#include <vector>

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

namespace romopt::sim::bullet_internal {

class DistanceConstraint : public btMultiBodyConstraint {
 public:
  /// Points in link-local coordinates (link -1: the base).
  DistanceConstraint(btMultiBody* body, int link_a, const btVector3& point_a, int link_b, const btVector3& point_b,
                     btScalar distance);
  void finalizeMultiDof() override;
  int getIslandIdA() const override;
  int getIslandIdB() const override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;
  void debugDraw(class btIDebugDraw*) override {}

  /// Current length minus the target (m), at the multibody's cached state.
  btScalar error() const;

 private:
  int link_b_;
  btVector3 point_a_, point_b_;
  btScalar distance_;
  std::vector<btScalar> jac_a_, jac_b_;
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
};

}  // namespace romopt::sim::bullet_internal
