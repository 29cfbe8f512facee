// The templated algorithms with ceres::Jet (as the IK uses them through Ceres autodiff).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace romopt::multibody::test {
namespace {

using Jet = ceres::Jet<double, 4>;

TEST(MultibodyJet, KinematicsAndDynamicsWithCeresJet) {
  for (auto& [name, m] : testModels()) {
    const Eigen::VectorXd q = randomConfiguration(m, 5);
    const Eigen::VectorXd v = randomVector(m.nv, 6), a = randomVector(m.nv, 7);
    // seed the last (up to) 4 joint coordinates (1-dof: tangent = coordinate)
    const int nd = std::min(4, m.nv - (m.base == BaseType::kFloating ? 6 : 0));
    VectorX<Jet> qj = q.cast<Jet>();
    for (int k = 0; k < nd; ++k) qj(m.nq - 1 - k).v[k] = 1.0;
    const VectorX<Jet> vj = v.cast<Jet>(), aj = a.cast<Jet>();
    Data<Jet> dj(m);
    Data<double> d(m);
    const int f = static_cast<int>(m.frames.size()) - 1;
    const Vector3<Jet> pt(Jet(0.01), Jet(0.02), Jet(-0.03));
    forwardKinematics<Jet>(m, dj, qj, vj);
    const Vector3<Jet> p = pointPosition<Jet>(m, dj, f, pt);
    const Vector3<Jet> c = centerOfMass<Jet>(m, dj);
    forwardKinematics<double>(m, d, q, v);
    Eigen::Matrix3Xd J(3, m.nv);
    pointJacobian<double>(m, d, f, Eigen::Vector3d(0.01, 0.02, -0.03), J);
    const Eigen::Matrix3Xd Jc = centerOfMassJacobian<double>(m, d);
    for (int k = 0; k < nd; ++k)
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(p(r).v[k], J(r, m.nv - 1 - k), 1e-12) << name;
        EXPECT_NEAR(c(r).v[k], Jc(r, m.nv - 1 - k), 1e-12) << name;
      }
    const VectorX<Jet> tau = rnea<Jet>(m, dj, qj, vj, aj);
    rneaDerivatives<double>(m, d, q, v, a);
    for (int k = 0; k < nd; ++k)
      for (int r = 0; r < m.nv; ++r)
        EXPECT_NEAR(tau(r).v[k], d.dtau_dq(r, m.nv - 1 - k), 1e-9) << name;
    const VectorX<Jet> dd = forwardDynamics<Jet>(m, dj, qj, vj, tau);
    for (int r = 0; r < m.nv; ++r) EXPECT_NEAR(dd(r).a, a(r), 1e-9) << name;
    const VectorX<Jet> qn = integrate<Jet>(m, qj, vj, Jet(0.1));
    EXPECT_EQ(qn.size(), m.nq);
  }
}

}  // namespace
}  // namespace romopt::multibody::test
