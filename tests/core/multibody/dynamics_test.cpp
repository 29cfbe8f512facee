// Kinematics and dynamics: Jacobians, J̇v, CRBA/RNEA consistency, energy, derivatives vs FD.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "test_util.h"

namespace romopt::multibody::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kTol = 1e-6;

struct State {
  VectorXd q, v, a, tau;
};

State randomState(const Model& m, unsigned seed) {
  return {randomConfiguration(m, seed), randomVector(m.nv, seed + 100, 1.5),
          randomVector(m.nv, seed + 200, 2.0), randomVector(m.nv, seed + 300, 5.0)};
}

/// The last frame (a leaf link) and a point in it.
int leafFrame(const Model& m) { return static_cast<int>(m.frames.size()) - 1; }
const Eigen::Vector3d kPoint(0.03, -0.05, 0.07);

TEST(MultibodyDynamics, MassMatrixSymmetricPositiveDefiniteAndRneaConsistent) {
  for (auto& [name, m] : testModels()) {
    Data<double> d(m);
    for (unsigned s = 0; s < 5; ++s) {
      const State x = randomState(m, s);
      const MatrixXd M = crba<double>(m, d, x.q);
      EXPECT_LT(relErr(M, M.transpose()), 1e-14) << name;
      Eigen::SelfAdjointEigenSolver<MatrixXd> es(M);
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << name;
      const VectorXd h = bias<double>(m, d, x.q, x.v);
      const VectorXd tau = rnea<double>(m, d, x.q, x.v, x.a);
      EXPECT_LT(relErr(tau, M * x.a + h), 1e-12) << name;
      const VectorXd dd = forwardDynamics<double>(m, d, x.q, x.v, tau);
      EXPECT_LT(relErr(dd, x.a), 1e-9) << name;
      // M from the energy: T = ½ vᵀ M v
      forwardKinematics<double>(m, d, x.q, x.v);
      EXPECT_NEAR(kineticEnergy<double>(m, d, x.v), 0.5 * x.v.dot(M * x.v),
                  1e-12 * std::max(1.0, x.v.dot(M * x.v)))
          << name;
      // gravity = ∂U/∂q (tangent)
      const VectorXd g = gravity<double>(m, d, x.q);
      const MatrixXd dU = fdTangent(m, x.q, [&](const VectorXd& q) {
        Data<double> dd2(m);
        forwardKinematics<double>(m, dd2, q);
        return VectorXd::Constant(1, potentialEnergy<double>(m, dd2));
      });
      EXPECT_LT(relErr(dU.transpose(), g), kTol) << name;
    }
  }
}

TEST(MultibodyKinematics, JacobiansAndJdotV) {
  for (auto& [name, m] : testModels()) {
    Data<double> d(m);
    const int f = leafFrame(m);
    for (unsigned s = 0; s < 4; ++s) {
      const State x = randomState(m, 10 + s);
      forwardKinematics<double>(m, d, x.q, x.v);
      Eigen::Matrix3Xd J(3, m.nv);
      pointJacobian<double>(m, d, f, kPoint, J);
      const MatrixXd Jfd = fdTangent(m, x.q, [&](const VectorXd& q) {
        Data<double> dd(m);
        forwardKinematics<double>(m, dd, q);
        return VectorXd(pointPosition<double>(m, dd, f, kPoint));
      });
      EXPECT_LT(relErr(J, Jfd), kTol) << name;
      EXPECT_LT(relErr(pointVelocity<double>(m, d, f, kPoint), J * x.v), 1e-12) << name;
      // J̇ v: d/dt (J v) along q(t) = q ⊕ v t with v fixed
      const Eigen::Vector3d jdv = pointJdotV<double>(m, d, f, kPoint);
      auto vel = [&](double t) {
        Data<double> dd(m);
        forwardKinematics<double>(m, dd, integrate<double>(m, x.q, x.v, t), x.v);
        return pointVelocity<double>(m, dd, f, kPoint);
      };
      const double e = 1e-6;
      EXPECT_LT(relErr((vel(e) - vel(-e)) / (2 * e), jdv), kTol) << name;
      // with a: acceleration = J a + J̇ v
      forwardKinematics<double>(m, d, x.q, x.v, x.a);
      EXPECT_LT(relErr(pointAcceleration<double>(m, d, f, kPoint), J * x.a + jdv), 1e-10) << name;
      // frame Jacobian: linear part = point Jacobian at the frame origin; angular vs velocity
      Eigen::Matrix<double, 6, Eigen::Dynamic> Jf(6, m.nv);
      frameJacobian<double>(m, d, f, Jf);
      Eigen::Matrix3Xd J0(3, m.nv);
      pointJacobian<double>(m, d, f, Eigen::Vector3d::Zero(), J0);
      EXPECT_LT(relErr(Jf.topRows(3), J0), 1e-14) << name;
      EXPECT_LT(relErr(Jf * x.v, frameVelocity<double>(m, d, f)), 1e-12) << name;
      // centre of mass
      forwardKinematics<double>(m, d, x.q, x.v);
      const Eigen::Matrix3Xd Jc = centerOfMassJacobian<double>(m, d);
      const MatrixXd Jcfd = fdTangent(m, x.q, [&](const VectorXd& q) {
        Data<double> dd(m);
        forwardKinematics<double>(m, dd, q);
        return VectorXd(centerOfMass<double>(m, dd));
      });
      EXPECT_LT(relErr(Jc, Jcfd), kTol) << name;
      EXPECT_LT(relErr(centerOfMassVelocity<double>(m, d), Jc * x.v), 1e-12) << name;
      auto cvel = [&](double t) {
        Data<double> dd(m);
        forwardKinematics<double>(m, dd, integrate<double>(m, x.q, x.v, t), x.v);
        return centerOfMassVelocity<double>(m, dd);
      };
      EXPECT_LT(relErr((cvel(e) - cvel(-e)) / (2 * e), centerOfMassJdotV<double>(m, d)), kTol)
          << name;
    }
  }
}

TEST(MultibodyKinematics, IntegrateDifferenceAndRate) {
  for (auto& [name, m] : testModels()) {
    for (unsigned s = 0; s < 5; ++s) {
      const VectorXd q0 = randomConfiguration(m, 20 + s);
      const VectorXd v = randomVector(m.nv, 30 + s, 2.0);
      const VectorXd q1 = integrate<double>(m, q0, v, 0.7);
      const VectorXd dv = difference<double>(m, q0, q1);
      EXPECT_LT(relErr(dv, 0.7 * v), 1e-12) << name;
      const VectorXd q1b = integrate<double>(m, q0, dv, 1.0);
      EXPECT_LT(relErr(q1b, q1), 1e-12) << name;
      if (m.base == BaseType::kFloating) {
        EXPECT_NEAR(q1.segment<4>(3).norm(), 1.0, 1e-14);
      }
      // q̇ = N v = d/dt integrate(q, v, t) at 0
      const double e = 1e-6;
      const VectorXd rate = (integrate<double>(m, q0, v, e) - integrate<double>(m, q0, v, -e)) / (2 * e);
      EXPECT_LT(relErr(configurationRate<double>(m, q0, v), rate), kTol) << name;
      EXPECT_LT(relErr(configurationRateMatrix<double>(m, q0) * v, rate), kTol) << name;
    }
  }
}

TEST(MultibodyDynamics, EnergyConservedByUndampedForwardDynamics) {
  for (auto& [name, m] : testModels(/*damped=*/false)) {
    Model mm = m;
    Data<double> d(mm);
    VectorXd q = randomConfiguration(mm, 7);
    VectorXd v = randomVector(mm.nv, 8, 1.0);
    const VectorXd zero = VectorXd::Zero(mm.nv);
    auto energy = [&](const VectorXd& qq, const VectorXd& vv) {
      forwardKinematics<double>(mm, d, qq, vv);
      return kineticEnergy<double>(mm, d, vv) + potentialEnergy<double>(mm, d);
    };
    auto acc = [&](const VectorXd& qq, const VectorXd& vv) {
      return VectorXd(forwardDynamics<double>(mm, d, qq, vv, zero));
    };
    const double E0 = energy(q, v);
    const double dt = 1e-3;
    // RK4 on (q ∈ R^nq, v) with q̇ = N(q) v; the quaternion is renormalized after each step.
    auto qrate = [&](const VectorXd& qq, const VectorXd& vv) {
      return VectorXd(configurationRate<double>(mm, qq, vv));
    };
    for (int k = 0; k < 500; ++k) {
      const VectorXd k1v = acc(q, v), k1q = qrate(q, v);
      const VectorXd q2 = q + dt / 2 * k1q, v2 = v + dt / 2 * k1v;
      const VectorXd k2v = acc(q2, v2), k2q = qrate(q2, v2);
      const VectorXd q3 = q + dt / 2 * k2q, v3 = v + dt / 2 * k2v;
      const VectorXd k3v = acc(q3, v3), k3q = qrate(q3, v3);
      const VectorXd q4 = q + dt * k3q, v4 = v + dt * k3v;
      const VectorXd k4v = acc(q4, v4), k4q = qrate(q4, v4);
      q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      normalize<double>(mm, q);
    }
    const double E1 = energy(q, v);
    EXPECT_LT(std::abs(E1 - E0), 1e-6 * std::max(1.0, std::abs(E0))) << name << " " << E0 << " " << E1;
  }
}

TEST(MultibodyDerivatives, RneaDerivativesMatchFiniteDifferences) {
  for (auto& [name, m] : testModels()) {
    Data<double> d(m);
    for (unsigned s = 0; s < 4; ++s) {
      const State x = randomState(m, 40 + s);
      rneaDerivatives<double>(m, d, x.q, x.v, x.a);
      const MatrixXd dq = d.dtau_dq, dv = d.dtau_dv, M = d.M;
      const VectorXd tau = d.tau;
      Data<double> d2(m);
      EXPECT_LT(relErr(tau, rnea<double>(m, d2, x.q, x.v, x.a)), 1e-12) << name;
      EXPECT_LT(relErr(M, crba<double>(m, d2, x.q)), 1e-12) << name;
      const MatrixXd fq = fdTangent(m, x.q, [&](const VectorXd& q) {
        return VectorXd(rnea<double>(m, d2, q, x.v, x.a));
      });
      const MatrixXd fv = fdVector(x.v, [&](const VectorXd& v) {
        return VectorXd(rnea<double>(m, d2, x.q, v, x.a));
      });
      EXPECT_LT(relErr(dq, fq), kTol) << name;
      EXPECT_LT(relErr(dv, fv), kTol) << name;
    }
  }
}

TEST(MultibodyDerivatives, ForwardDynamicsDerivativesMatchFiniteDifferences) {
  for (auto& [name, m] : testModels()) {
    Data<double> d(m);
    for (unsigned s = 0; s < 3; ++s) {
      const State x = randomState(m, 50 + s);
      forwardDynamicsDerivatives<double>(m, d, x.q, x.v, x.tau);
      Data<double> d2(m);
      const MatrixXd fq = fdTangent(m, x.q, [&](const VectorXd& q) {
        return VectorXd(forwardDynamics<double>(m, d2, q, x.v, x.tau));
      }, 1e-5);
      const MatrixXd fv = fdVector(x.v, [&](const VectorXd& v) {
        return VectorXd(forwardDynamics<double>(m, d2, x.q, v, x.tau));
      });
      const MatrixXd ft = fdVector(x.tau, [&](const VectorXd& t) {
        return VectorXd(forwardDynamics<double>(m, d2, x.q, x.v, t));
      });
      EXPECT_LT(relErr(d.ddq_dq, fq), kTol) << name;
      EXPECT_LT(relErr(d.ddq_dv, fv), kTol) << name;
      EXPECT_LT(relErr(d.ddq_dtau, ft), kTol) << name;
    }
  }
}

}  // namespace
}  // namespace romopt::multibody::test
