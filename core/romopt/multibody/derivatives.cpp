// AD-based kinematic and constraint derivatives and constrained forward dynamics derivatives
// (see derivatives.h). Forward-mode AD with Eigen's AutoDiffScalar over fixed-size chunks of
// kChunk directions: the tangent directions of q (seeded by the first-order retraction
// q ⊕ δ ≈ (p + R δ_lin, quat ⊗ (δ_ang/2, 1), joints + δ), exact for first derivatives), then
// the directions of v.
#include "romopt/multibody/derivatives.h"

// Eigen's LLT member of Data<AD> trips a false -Wmaybe-uninitialized in AutoDiffScalar.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <unsupported/Eigen/AutoDiff>

namespace romopt::multibody {

namespace {

constexpr int kChunk = 16;
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, kChunk, 1>>;

AD seeded(double value, int dir, int d0) {
  AD x(value);
  const int slot = dir - d0;
  if (slot >= 0 && slot < kChunk) x.derivatives()(slot) = 1.0;
  return x;
}

}  // namespace

struct DerivativeWorkspace::Impl {
  explicit Impl(const Model& m)
      : data(m), q(m.nq), v(m.nv), a(m.nv), Jp(3, m.nv), Jq(3, m.nv), Jtl(m.nv) {}
  Data<AD> data;
  VectorX<AD> q, v, a;
  Matrix3X<AD> Jp, Jq;
  VectorX<AD> phi, vel, acc, Jtl;
  MatrixX<AD> J;

  /// Seeds q, v (directions [q tangent 0..nv), v nv..2nv)), a constant, for chunk d0.
  void seed(const Model& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
            const Eigen::VectorXd& a0, int d0) {
    const int nv = model.nv;
    VectorX<AD> delta(nv);
    for (int k = 0; k < nv; ++k) delta(k) = seeded(0.0, k, d0);
    if (model.base == BaseType::kFloating) {
      const Eigen::Matrix3d R =
          internal::quatToRotation<double>(q0(3), q0(4), q0(5), q0(6));
      const Vector3<AD> dl = delta.head<3>();
      q.head<3>() = q0.head<3>().cast<AD>() + R.cast<AD>() * dl;
      Eigen::Matrix<AD, 4, 1> dq;
      dq << delta(3) * 0.5, delta(4) * 0.5, delta(5) * 0.5, AD(1.0);
      const Eigen::Matrix<AD, 4, 1> quat = q0.segment<4>(3).cast<AD>();
      q.segment<4>(3) = internal::quatMul<AD>(quat, dq);
      for (int k = 6; k < nv; ++k) q(k + 1) = AD(q0(k + 1)) + delta(k);
    } else {
      for (int k = 0; k < nv; ++k) q(k) = AD(q0(k)) + delta(k);
    }
    for (int k = 0; k < nv; ++k) {
      v(k) = seeded(v0(k), nv + k, d0);
      a(k) = AD(a0(k));
    }
  }
};

DerivativeWorkspace::DerivativeWorkspace(const Model& model)
    : impl_(std::make_unique<Impl>(model)) {}
DerivativeWorkspace::~DerivativeWorkspace() = default;
DerivativeWorkspace::DerivativeWorkspace(DerivativeWorkspace&&) noexcept = default;
DerivativeWorkspace& DerivativeWorkspace::operator=(DerivativeWorkspace&&) noexcept = default;

namespace {

/// Writes the derivatives of x (rows) in the chunk at d0 into Dq (q directions) and Dv.
template <class Vec>
void extract(const Vec& x, int d0, int nv, Eigen::Ref<Eigen::MatrixXd> Dq,
             Eigen::Ref<Eigen::MatrixXd> Dv) {
  for (int slot = 0; slot < kChunk; ++slot) {
    const int d = d0 + slot;
    if (d >= 2 * nv) break;
    for (int r = 0; r < x.size(); ++r) {
      const double g = x(r).derivatives()(slot);
      if (d < nv)
        Dq(r, d) = g;
      else
        Dv(r, d - nv) = g;
    }
  }
}

void pointLike(const Model& model, DerivativeWorkspace& ws, const Eigen::VectorXd& q,
               const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out,
               int frame, const Eigen::Vector3d* point) {
  auto& w = ws.impl();
  const int nv = model.nv;
  out.dp_dq.setZero(3, nv);
  out.dpdot_dq.setZero(3, nv);
  out.dpdot_dv.setZero(3, nv);
  out.dpddot_dq.setZero(3, nv);
  out.dpddot_dv.setZero(3, nv);
  Eigen::MatrixXd scratch(3, nv);
  for (int d0 = 0; d0 < 2 * nv; d0 += kChunk) {
    w.seed(model, q, v, a, d0);
    forwardKinematics<AD>(model, w.data, w.q, w.v, w.a);
    Vector3<AD> p, pd, pdd;
    if (point) {
      const Vector3<AD> pt = point->cast<AD>();
      p = pointPosition<AD>(model, w.data, frame, pt);
      pd = pointVelocity<AD>(model, w.data, frame, pt);
      pdd = pointAcceleration<AD>(model, w.data, frame, pt);
    } else {
      p = centerOfMass<AD>(model, w.data);
      pd = centerOfMassVelocity<AD>(model, w.data);
      pdd = centerOfMassAcceleration<AD>(model, w.data);
    }
    if (d0 == 0)
      for (int k = 0; k < 3; ++k) {
        out.p(k) = p(k).value();
        out.pdot(k) = pd(k).value();
        out.pddot(k) = pdd(k).value();
      }
    extract(p, d0, nv, out.dp_dq, scratch);
    extract(pd, d0, nv, out.dpdot_dq, out.dpdot_dv);
    extract(pdd, d0, nv, out.dpddot_dq, out.dpddot_dv);
  }
}

}  // namespace

void pointDerivatives(const Model& model, DerivativeWorkspace& ws, int frame,
                      const Eigen::Vector3d& point, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out) {
  pointLike(model, ws, q, v, a, out, frame, &point);
}

void comDerivatives(const Model& model, DerivativeWorkspace& ws, const Eigen::VectorXd& q,
                    const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out) {
  pointLike(model, ws, q, v, a, out, -1, nullptr);
}

void constraintDerivatives(const Model& model, DerivativeWorkspace& ws, const ConstraintSet& set,
                           const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                           const Eigen::VectorXd& a, const Eigen::VectorXd& lambda,
                           ConstraintDerivatives& out) {
  auto& w = ws.impl();
  const int nv = model.nv, m = set.dim();
  if (w.phi.size() != m) {
    w.phi.resize(m);
    w.vel.resize(m);
    w.acc.resize(m);
    w.J.resize(m, nv);
  }
  out.phi.resize(m);
  out.Jv.resize(m);
  out.acc.resize(m);
  out.J.resize(m, nv);
  out.dJv_dq.setZero(m, nv);
  out.dacc_dq.setZero(m, nv);
  out.dacc_dv.setZero(m, nv);
  out.dJtlambda_dq.setZero(nv, nv);
  Eigen::MatrixXd scratch_m(m, nv), scratch_n(nv, nv), scratch_J(m, nv);
  const VectorX<AD> lam = lambda.cast<AD>();
  for (int d0 = 0; d0 < 2 * nv; d0 += kChunk) {
    w.seed(model, q, v, a, d0);
    forwardKinematics<AD>(model, w.data, w.q, w.v, w.a);
    const bool has_q = d0 < nv;
    internal::constraintRows<AD>(model, w.data, set, &w.phi, has_q ? &w.J : nullptr, &w.vel,
                                 &w.acc, w.Jp, w.Jq);
    if (d0 == 0) {
      for (int r = 0; r < m; ++r) {
        out.phi(r) = w.phi(r).value();
        out.Jv(r) = w.vel(r).value();
        out.acc(r) = w.acc(r).value();
        for (int c = 0; c < nv; ++c) out.J(r, c) = w.J(r, c).value();
      }
    }
    extract(w.vel, d0, nv, out.dJv_dq, scratch_m);
    extract(w.acc, d0, nv, out.dacc_dq, out.dacc_dv);
    if (has_q && m > 0) {
      w.Jtl.noalias() = w.J.transpose() * lam;
      extract(w.Jtl, d0, nv, out.dJtlambda_dq, scratch_n);
    }
  }
}

void constrainedForwardDynamicsDerivatives(const Model& model, Data<double>& data,
                                           const ConstraintSet& set,
                                           ConstraintData<double>& cdata, DerivativeWorkspace& ws,
                                           const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                           const Eigen::VectorXd& tau,
                                           ConstrainedDynamicsDerivatives& out) {
  const int nv = model.nv, m = cdata.m;
  constrainedForwardDynamics<double>(model, data, set, cdata, q, v, tau);
  out.ddq = cdata.ddq;
  out.lambda = cdata.lambda;
  rneaDerivatives<double>(model, data, q, v, cdata.ddq);
  ConstraintDerivatives cd;
  constraintDerivatives(model, ws, set, q, v, cdata.ddq, cdata.lambda, cd);
  // K [dv̇; dλ] = [R1; R2]:  dv̇ = M⁻¹ (R1 + Jᵀ dλ),  A dλ = R2 − J M⁻¹ R1.
  auto solve = [&](Eigen::MatrixXd& R1, const Eigen::MatrixXd& R2, Eigen::MatrixXd& ddq,
                   Eigen::MatrixXd& dlam) {
    data.llt.solveInPlace(R1);  // Y = M⁻¹ R1
    const int n = static_cast<int>(R1.cols());
    dlam.resize(m, n);
    if (m > 0) {
      dlam = R2;
      dlam.noalias() -= cdata.J * R1;
      Eigen::VectorXd col(m);
      for (int c = 0; c < n; ++c) {
        col = dlam.col(c);
        internal::ldltSolveThresholded<double>(cdata.ldlt, col, 1e-11);
        dlam.col(c) = col;
      }
      R1.noalias() += cdata.MinvJt * dlam;
    }
    ddq = R1;
  };
  Eigen::MatrixXd R1 = -data.dtau_dq + cd.dJtlambda_dq;
  solve(R1, Eigen::MatrixXd(-cd.dacc_dq), out.ddq_dq, out.dlambda_dq);
  R1 = -data.dtau_dv;
  solve(R1, Eigen::MatrixXd(-cd.dacc_dv), out.ddq_dv, out.dlambda_dv);
  R1.setIdentity(nv, nv);
  solve(R1, Eigen::MatrixXd::Zero(m, nv), out.ddq_dtau, out.dlambda_dtau);
}

}  // namespace romopt::multibody
