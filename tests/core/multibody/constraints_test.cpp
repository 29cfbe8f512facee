// Constraints, constrained forward dynamics, AD-based kinematic derivatives and constrained FD
// derivatives, each against central differences.
#include <gtest/gtest.h>

#include <Eigen/QR>

#include "test_util.h"

namespace romopt::multibody::test {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr double kTol = 1e-6;

struct Case {
  std::string name;
  Model model;
  ConstraintSet set;
  bool full_rank = true;
};

ConstraintSet cassieSet(const Model& m, bool full) {
  ConstraintSet s;
  for (const char* toe : {"toe_left", "toe_right"}) {
    const int f = m.frameId(toe);
    s.contacts.push_back({f, Vector3d(-0.0457, 0.112, 0), {true, true, true}, Vector3d::Zero()});
    if (full) s.contacts.push_back({f, Vector3d(0.088, 0, 0), {true, true, true}, Vector3d::Zero()});
  }
  s.distances.push_back({m.frameId("heel_spring_left"), Vector3d(0.11877, -0.01, 0),
                         m.frameId("thigh_left"), Vector3d(0, 0, 0.045), 0.5012});
  s.distances.push_back({m.frameId("heel_spring_right"), Vector3d(0.11877, -0.01, 0),
                         m.frameId("thigh_right"), Vector3d(0, 0, -0.045), 0.5012});
  return s;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (auto& [name, m] : testModels()) {
    Case c{name, m, {}, true};
    if (name == "double_pendulum") {
      c.set.distances.push_back({m.frameId("link2"), Vector3d(0, 0, -0.8), m.frameId("base"),
                                 Vector3d(0.5, 0.1, -1.0), 1.0});
    } else if (name == "floating_chain") {
      c.set.contacts.push_back({m.frameId("sensor"), Vector3d(0.01, 0.02, -0.05)});
      c.set.contacts.push_back(
          {m.frameId("b2"), Vector3d(0.05, 0, -0.1), {true, false, true}, Vector3d::Zero()});
      c.set.distances.push_back({m.frameId("a1"), Vector3d(0.1, 0, -0.2), m.frameId("b1"),
                                 Vector3d(0, 0.03, -0.1), 0.4});
    } else if (name == "five_link") {
      c.set.contacts.push_back(PointContact::planar(m.frameId("left_lower_leg"), Vector3d(0, 0, -0.5)));
    } else if (name == "cassie") {
      c.set = cassieSet(m, false);
      out.push_back(c);
      c.name = "cassie_redundant";
      c.set = cassieSet(m, true);
      c.full_rank = false;
    }
    out.push_back(c);
  }
  return out;
}

TEST(MultibodyConstraints, JacobianJdotVAndConstrainedDynamics) {
  for (auto& c : cases()) {
    const Model& m = c.model;
    Data<double> d(m);
    ConstraintData<double> cd(m, c.set);
    for (unsigned s = 0; s < 3; ++s) {
      const VectorXd q = randomConfiguration(m, 60 + s);
      VectorXd v = randomVector(m.nv, 70 + s);
      const VectorXd tau = randomVector(m.nv, 80 + s, 5.0);
      if (!c.full_rank) {
        // redundant rows are consistent only on states with J v = 0 (as for held contacts)
        computeConstraints<double>(m, d, c.set, cd, q);
        const MatrixXd J0 = cd.J;
        v -= J0.transpose() * J0.transpose().completeOrthogonalDecomposition().solve(v);
        EXPECT_LT((J0 * v).norm(), 1e-12);
      }
      computeConstraints<double>(m, d, c.set, cd, q, v);
      const MatrixXd J = cd.J;
      const VectorXd jdv = cd.Jdotv;
      const MatrixXd Jfd = fdTangent(m, q, [&](const VectorXd& qq) {
        Data<double> d2(m);
        ConstraintData<double> c2(m, c.set);
        computeConstraints<double>(m, d2, c.set, c2, qq);
        return VectorXd(c2.phi);
      });
      EXPECT_LT(relErr(J, Jfd), kTol) << c.name;
      auto jv = [&](double t) {
        Data<double> d2(m);
        ConstraintData<double> c2(m, c.set);
        const VectorXd qt = integrate<double>(m, q, v, t);
        computeConstraints<double>(m, d2, c.set, c2, qt);
        return VectorXd(c2.J * v);
      };
      const double e = 1e-6;
      EXPECT_LT(relErr((jv(e) - jv(-e)) / (2 * e), jdv), kTol) << c.name;

      constrainedForwardDynamics<double>(m, d, c.set, cd, q, v, tau);
      const VectorXd acc = cd.J * cd.ddq + cd.Jdotv;
      EXPECT_LT(acc.cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, cd.Jdotv.cwiseAbs().maxCoeff()))
          << c.name;
      Data<double> d2(m);
      const VectorXd res = rnea<double>(m, d2, q, v, cd.ddq) - tau - cd.J.transpose() * cd.lambda;
      EXPECT_LT(res.cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, tau.cwiseAbs().maxCoeff()))
          << c.name;
      EXPECT_EQ(cd.rank, c.full_rank ? cd.m : cd.m - 2) << c.name;
      if (c.name == "cassie_redundant") {
        // same constraint manifold as the front points + the rear points' x, z rows
        ConstraintSet red = c.set;
        red.contacts[1].axes = {true, false, true};
        red.contacts[3].axes = {true, false, true};
        ConstraintData<double> cr(m, red);
        constrainedForwardDynamics<double>(m, d2, red, cr, q, v, tau);
        EXPECT_EQ(cr.rank, cr.m);
        EXPECT_LT(relErr(cr.ddq, cd.ddq), 1e-7) << c.name;
      }
    }
  }
}

TEST(MultibodyDerivatives, PointAndComDerivativesMatchFiniteDifferences) {
  for (auto& [name, m] : testModels()) {
    DerivativeWorkspace ws(m);
    const int f = static_cast<int>(m.frames.size()) - 1;
    const Vector3d pt(0.02, 0.01, -0.04);
    for (unsigned s = 0; s < 2; ++s) {
      const VectorXd q = randomConfiguration(m, 90 + s), v = randomVector(m.nv, 91 + s);
      const VectorXd a = randomVector(m.nv, 92 + s);
      for (int which = 0; which < 2; ++which) {
        PointDerivatives pd;
        if (which == 0)
          pointDerivatives(m, ws, f, pt, q, v, a, pd);
        else
          comDerivatives(m, ws, q, v, a, pd);
        auto eval = [&](const VectorXd& qq, const VectorXd& vv) {
          Data<double> d(m);
          forwardKinematics<double>(m, d, qq, vv, a);
          VectorXd r(9);
          if (which == 0)
            r << pointPosition<double>(m, d, f, pt), pointVelocity<double>(m, d, f, pt),
                pointAcceleration<double>(m, d, f, pt);
          else
            r << centerOfMass<double>(m, d), centerOfMassVelocity<double>(m, d),
                centerOfMassAcceleration<double>(m, d);
          return r;
        };
        const VectorXd r0 = eval(q, v);
        EXPECT_LT(relErr(pd.p, r0.head(3)), 1e-12) << name;
        EXPECT_LT(relErr(pd.pdot, r0.segment(3, 3)), 1e-12) << name;
        EXPECT_LT(relErr(pd.pddot, r0.tail(3)), 1e-12) << name;
        const MatrixXd Dq = fdTangent(m, q, [&](const VectorXd& qq) { return eval(qq, v); });
        const MatrixXd Dv = fdVector(v, [&](const VectorXd& vv) { return eval(q, vv); });
        EXPECT_LT(relErr(pd.dp_dq, Dq.topRows(3)), kTol) << name << which;
        EXPECT_LT(relErr(pd.dpdot_dq, Dq.middleRows(3, 3)), kTol) << name << which;
        EXPECT_LT(relErr(pd.dpdot_dv, Dv.middleRows(3, 3)), kTol) << name << which;
        EXPECT_LT(relErr(pd.dpddot_dq, Dq.bottomRows(3)), kTol) << name << which;
        EXPECT_LT(relErr(pd.dpddot_dv, Dv.bottomRows(3)), kTol) << name << which;
      }
    }
  }
}

TEST(MultibodyDerivatives, ConstraintAndConstrainedDynamicsDerivativesMatchFiniteDifferences) {  // and constraintForceDerivatives
  for (auto& c : cases()) {
    const Model& m = c.model;
    Data<double> d(m);
    ConstraintData<double> cd(m, c.set);
    DerivativeWorkspace ws(m);
    for (unsigned s = 0; s < 2; ++s) {
      const VectorXd q = randomConfiguration(m, 100 + s), v = randomVector(m.nv, 101 + s);
      const VectorXd a = randomVector(m.nv, 102 + s), tau = randomVector(m.nv, 103 + s, 5.0);
      const VectorXd lam = randomVector(cd.m, 104 + s, 3.0);
      ConstraintDerivatives k;
      constraintDerivatives(m, ws, c.set, q, v, a, lam, k);
      auto eval = [&](const VectorXd& qq, const VectorXd& vv) {
        Data<double> d2(m);
        ConstraintData<double> c2(m, c.set);
        computeConstraints<double>(m, d2, c.set, c2, qq, vv);
        VectorXd r(3 * c2.m + m.nv);
        r << c2.phi, c2.J * vv, c2.J * a + c2.Jdotv, c2.J.transpose() * lam;
        return r;
      };
      const int mm = cd.m;
      const VectorXd r0 = eval(q, v);
      EXPECT_LT(relErr(k.phi, r0.head(mm)), 1e-12) << c.name;
      EXPECT_LT(relErr(k.acc, r0.segment(2 * mm, mm)), 1e-10) << c.name;
      const MatrixXd Dq = fdTangent(m, q, [&](const VectorXd& qq) { return eval(qq, v); });
      const MatrixXd Dv = fdVector(v, [&](const VectorXd& vv) { return eval(q, vv); });
      EXPECT_LT(relErr(k.J, Dq.topRows(mm)), kTol) << c.name;
      EXPECT_LT(relErr(k.dJv_dq, Dq.middleRows(mm, mm)), kTol) << c.name;
      EXPECT_LT(relErr(k.dacc_dq, Dq.middleRows(2 * mm, mm)), kTol) << c.name;
      EXPECT_LT(relErr(k.dacc_dv, Dv.middleRows(2 * mm, mm)), kTol) << c.name;
      EXPECT_LT(relErr(k.dJtlambda_dq, Dq.bottomRows(m.nv)), kTol) << c.name;
      // The position-level variant: the same φ, J and ∂(Jᵀλ)/∂q (to round-off).
      ConstraintDerivatives kp;
      constraintForceDerivatives(m, ws, c.set, q, lam, kp);
      EXPECT_LT(relErr(kp.phi, k.phi), 1e-12) << c.name;
      EXPECT_LT(relErr(kp.J, k.J), 1e-12) << c.name;
      EXPECT_LT(relErr(kp.dJtlambda_dq, k.dJtlambda_dq), 1e-12) << c.name;
      EXPECT_LT(relErr(kp.dJtlambda_dq, Dq.bottomRows(m.nv)), kTol) << c.name;

      if (!c.full_rank) continue;
      ConstrainedDynamicsDerivatives cdd;
      constrainedForwardDynamicsDerivatives(m, d, c.set, cd, ws, q, v, tau, cdd);
      auto cfd = [&](const VectorXd& qq, const VectorXd& vv, const VectorXd& tt) {
        Data<double> d2(m);
        ConstraintData<double> c2(m, c.set);
        constrainedForwardDynamics<double>(m, d2, c.set, c2, qq, vv, tt);
        VectorXd r(m.nv + c2.m);
        r << c2.ddq, c2.lambda;
        return r;
      };
      const MatrixXd Fq = fdTangent(m, q, [&](const VectorXd& qq) { return cfd(qq, v, tau); }, 1e-5);
      const MatrixXd Fv = fdVector(v, [&](const VectorXd& vv) { return cfd(q, vv, tau); });
      const MatrixXd Ft = fdVector(tau, [&](const VectorXd& tt) { return cfd(q, v, tt); });
      const int n = m.nv;
      EXPECT_LT(relErr(cdd.ddq_dq, Fq.topRows(n)), kTol) << c.name;
      EXPECT_LT(relErr(cdd.ddq_dv, Fv.topRows(n)), kTol) << c.name;
      EXPECT_LT(relErr(cdd.ddq_dtau, Ft.topRows(n)), kTol) << c.name;
      EXPECT_LT(relErr(cdd.dlambda_dq, Fq.bottomRows(mm)), kTol) << c.name;
      EXPECT_LT(relErr(cdd.dlambda_dv, Fv.bottomRows(mm)), kTol) << c.name;
      EXPECT_LT(relErr(cdd.dlambda_dtau, Ft.bottomRows(mm)), kTol) << c.name;
    }
  }
}

}  // namespace
}  // namespace romopt::multibody::test
