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
      : data(m), ddata(m), q(m.nq), v(m.nv), a(m.nv), Jp(3, m.nv), Jq(3, m.nv), Jtl(m.nv) {}
  Data<AD> data;
  Data<double> ddata;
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


/// Analytical derivatives of a point fixed in `frame` after forwardKinematics(q, v, a) in
/// double: position (Dp = J), velocity (Dvq, Dvv = J), acceleration J a + J̇ v (Daq, Dav).
/// Perturbing joint column s of an ancestor body k (parent p): dp = s_lin + s_ang × p,
/// dV = s × (V − V_p), dA = s × (A − A_p) − (s × V_p) × (V − V_p) (q); dV = s,
/// dA = s × V + (V_p + V_k) × s (v).
/// The same for the world point p fixed in body b, scaled by `weight` and ADDED to the outputs
/// (weight 1 on zeroed outputs: pointKinematicsDerivatives; the mass-weighted sum over the
/// bodies' centres of mass: the CoM's).
void addBodyPointKinematicsDerivatives(const Model& model, const Data<double>& d, int b,
                                       const Eigen::Vector3d& p, double weight,
                                       Eigen::Ref<Eigen::Matrix3Xd> Dp, Eigen::Ref<Eigen::Matrix3Xd> Dvq,
                                       Eigen::Ref<Eigen::Matrix3Xd> Dvv, Eigen::Ref<Eigen::Matrix3Xd> Daq,
                                       Eigen::Ref<Eigen::Matrix3Xd> Dav) {
  using internal::crossMotion;
  using V3 = Eigen::Vector3d;
  using V6 = Vector6<double>;
  const bool unit = weight == 1.0;  // unscaled: the point itself
  const V6& V = d.ov[b];
  const V6& A = d.oa[b];
  const V3 w = V.tail<3>(), al = A.tail<3>();
  const V3 vp = V.head<3>() + w.cross(p);
  for (int k = b; k >= 0; k = model.bodies[k].parent) {
    const Body& bk = model.bodies[k];
    const int pk = bk.parent;
    const V6 Vp = pk >= 0 ? d.ov[pk] : V6::Zero();
    const V6 Ap = pk >= 0 ? d.oa[pk] : V6::Zero();
    const V6 Vrel = V - Vp, Arel = A - Ap;
    const V6 Vpk = Vp + d.ov[k];
    for (int c = bk.idx_v; c < bk.idx_v + bk.nv; ++c) {
      const V6 s = d.J.col(c);
      const V3 sl = s.head<3>(), sa = s.tail<3>();
      const V3 dp = sl + sa.cross(p);
      // q
      const V6 dV = crossMotion<double>(s, Vrel);
      const V6 dA = crossMotion<double>(s, Arel) - crossMotion<double>(crossMotion<double>(s, Vp), Vrel);
      const V3 dvp = dV.head<3>() + dV.tail<3>().cross(p) + w.cross(dp);
      const V3 daq = dA.head<3>() + dA.tail<3>().cross(p) + al.cross(dp) + dV.tail<3>().cross(vp) + w.cross(dvp);
      // v
      const V6 dAv = crossMotion<double>(s, V) + crossMotion<double>(Vpk, s);
      const V3 dav = dAv.head<3>() + dAv.tail<3>().cross(p) + sa.cross(vp) + w.cross(dp);
      if (unit) {
        Dp.col(c) += dp;
        Dvv.col(c) += dp;
        Dvq.col(c) += dvp;
        Daq.col(c) += daq;
        Dav.col(c) += dav;
      } else {
        Dp.col(c) += weight * dp;
        Dvv.col(c) += weight * dp;
        Dvq.col(c) += weight * dvp;
        Daq.col(c) += weight * daq;
        Dav.col(c) += weight * dav;
      }
    }
  }
}

void pointKinematicsDerivatives(const Model& model, const Data<double>& d, int frame,
                                const Eigen::Vector3d& point, Eigen::Ref<Eigen::Matrix3Xd> Dp,
                                Eigen::Ref<Eigen::Matrix3Xd> Dvq, Eigen::Ref<Eigen::Matrix3Xd> Dvv,
                                Eigen::Ref<Eigen::Matrix3Xd> Daq,
                                Eigen::Ref<Eigen::Matrix3Xd> Dav) {
  Dp.setZero();
  Dvq.setZero();
  Dvv.setZero();
  Daq.setZero();
  Dav.setZero();
  const int b = model.frames[frame].body;
  if (b < 0) return;
  addBodyPointKinematicsDerivatives(model, d, b, pointPosition<double>(model, d, frame, point), 1.0, Dp, Dvq, Dvv,
                                    Daq, Dav);
}

/// G += ∂(J_pᵀ f)/∂q for a constant world force f at a point fixed in `frame` (nv × nv).
void addJtForceDerivative(const Model& model, const Data<double>& d, int frame,
                          const Eigen::Vector3d& point, const Eigen::Vector3d& f,
                          Eigen::MatrixXd& G) {
  using V3 = Eigen::Vector3d;
  using V6 = Vector6<double>;
  const int b = model.frames[frame].body;
  if (b < 0) return;
  const V3 p = pointPosition<double>(model, d, frame, point);
  V6 F;
  F << f, p.cross(f);
  // columns j (perturbation) and rows c, both on the ancestor chain of b
  for (int kj = b; kj >= 0; kj = model.bodies[kj].parent) {
    const Body& bj = model.bodies[kj];
    for (int j = bj.idx_v; j < bj.idx_v + bj.nv; ++j) {
      const V6 s = d.J.col(j);
      const V3 dp = s.head<3>() + s.tail<3>().cross(p);
      V6 dF;
      dF << V3::Zero(), dp.cross(f);
      const V6 dFsub = dF - internal::crossForce<double>(s, F);
      bool below = true;  // rows of bodies between kj and b (kc ⪰ kj)
      for (int kc = b; kc >= 0; kc = model.bodies[kc].parent) {
        const Body& bc = model.bodies[kc];
        for (int c = bc.idx_v; c < bc.idx_v + bc.nv; ++c)
          G(c, j) += d.J.col(c).dot(below ? dFsub : dF);
        if (kc == kj) below = false;
      }
    }
  }
}
}  // namespace

void pointDerivatives(const Model& model, DerivativeWorkspace& ws, int frame,
                      const Eigen::Vector3d& point, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out) {
  Data<double>& d = ws.impl().ddata;
  forwardKinematics<double>(model, d, q, v, a);
  const int nv = model.nv;
  out.dp_dq.resize(3, nv);
  out.dpdot_dq.resize(3, nv);
  out.dpdot_dv.resize(3, nv);
  out.dpddot_dq.resize(3, nv);
  out.dpddot_dv.resize(3, nv);
  out.p = pointPosition<double>(model, d, frame, point);
  out.pdot = pointVelocity<double>(model, d, frame, point);
  out.pddot = pointAcceleration<double>(model, d, frame, point);
  pointKinematicsDerivatives(model, d, frame, point, out.dp_dq, out.dpdot_dq, out.dpdot_dv,
                             out.dpddot_dq, out.dpddot_dv);
}

void comDerivatives(const Model& model, DerivativeWorkspace& ws, const Eigen::VectorXd& q,
                    const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out) {
  // c = Σ m_i p_i / Σ m_i over the bodies' centres of mass p_i: the mass-weighted sum of their
  // analytical point derivatives (the same numbers as comDerivativesAutoDiff to round-off, ~10x
  // cheaper on Cassie).
  Data<double>& d = ws.impl().ddata;
  forwardKinematics<double>(model, d, q, v, a);
  const int nv = model.nv;
  out.dp_dq.setZero(3, nv);
  out.dpdot_dq.setZero(3, nv);
  out.dpdot_dv.setZero(3, nv);
  out.dpddot_dq.setZero(3, nv);
  out.dpddot_dv.setZero(3, nv);
  out.p = centerOfMass<double>(model, d);
  out.pdot = centerOfMassVelocity<double>(model, d);
  out.pddot = centerOfMassAcceleration<double>(model, d);
  double mtot = 0.0;
  for (const Body& b : model.bodies) mtot += b.mass;
  if (!(mtot > 0.0)) return;
  for (int i = 0; i < model.nbodies(); ++i) {
    const Body& b = model.bodies[i];
    if (b.mass == 0.0) continue;
    const Eigen::Vector3d p = d.op[i] + d.oR[i] * b.com;
    addBodyPointKinematicsDerivatives(model, d, i, p, b.mass / mtot, out.dp_dq, out.dpdot_dq, out.dpdot_dv,
                                      out.dpddot_dq, out.dpddot_dv);
  }
}

void comDerivativesAutoDiff(const Model& model, DerivativeWorkspace& ws, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& v, const Eigen::VectorXd& a, PointDerivatives& out) {
  pointLike(model, ws, q, v, a, out, -1, nullptr);
}

void constraintDerivatives(const Model& model, DerivativeWorkspace& ws, const ConstraintSet& set,
                           const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                           const Eigen::VectorXd& a, const Eigen::VectorXd& lambda,
                           ConstraintDerivatives& out) {
  // Analytical: point derivatives (pointKinematicsDerivatives), the distance rows by the chain
  // rule, ∂(Jᵀλ)/∂q by addJtForceDerivative.
  auto& w = ws.impl();
  Data<double>& d = w.ddata;
  const int nv = model.nv, m = set.dim();
  forwardKinematics<double>(model, d, q, v, a);
  out.phi.resize(m);
  out.Jv.resize(m);
  out.acc.resize(m);
  out.J.resize(m, nv);
  out.dJv_dq.resize(m, nv);
  out.dacc_dq.resize(m, nv);
  out.dacc_dv.resize(m, nv);
  out.dJtlambda_dq.setZero(nv, nv);
  Eigen::Matrix3Xd P[2], Vq[2], Vv[2], Aq[2], Av[2];
  for (int i = 0; i < 2; ++i) {
    P[i].resize(3, nv);
    Vq[i].resize(3, nv);
    Vv[i].resize(3, nv);
    Aq[i].resize(3, nv);
    Av[i].resize(3, nv);
  }
  int row = 0;
  for (const PointContact& c : set.contacts) {
    pointKinematicsDerivatives(model, d, c.frame, c.point, P[0], Vq[0], Vv[0], Aq[0], Av[0]);
    const Eigen::Vector3d p = pointPosition<double>(model, d, c.frame, c.point);
    const Eigen::Vector3d vp = pointVelocity<double>(model, d, c.frame, c.point);
    const Eigen::Vector3d ap = pointAcceleration<double>(model, d, c.frame, c.point);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      if (!c.axes[k]) continue;
      out.phi(row) = p(k) - c.anchor(k);
      out.Jv(row) = vp(k);
      out.acc(row) = ap(k);
      out.J.row(row) = P[0].row(k);
      out.dJv_dq.row(row) = Vq[0].row(k);
      out.dacc_dq.row(row) = Aq[0].row(k);
      out.dacc_dv.row(row) = Av[0].row(k);
      f(k) = lambda(row);
      ++row;
    }
    addJtForceDerivative(model, d, c.frame, c.point, f, out.dJtlambda_dq);
  }
  for (const DistanceConstraint& dc : set.distances) {
    pointKinematicsDerivatives(model, d, dc.frame_a, dc.point_a, P[0], Vq[0], Vv[0], Aq[0], Av[0]);
    pointKinematicsDerivatives(model, d, dc.frame_b, dc.point_b, P[1], Vq[1], Vv[1], Aq[1], Av[1]);
    const Eigen::Vector3d r = pointPosition<double>(model, d, dc.frame_a, dc.point_a) -
                              pointPosition<double>(model, d, dc.frame_b, dc.point_b);
    const Eigen::Vector3d rd = pointVelocity<double>(model, d, dc.frame_a, dc.point_a) -
                               pointVelocity<double>(model, d, dc.frame_b, dc.point_b);
    const Eigen::Vector3d rdd = pointAcceleration<double>(model, d, dc.frame_a, dc.point_a) -
                                pointAcceleration<double>(model, d, dc.frame_b, dc.point_b);
    const double n = r.norm();
    const Eigen::Vector3d e = r / n;
    const double erd = e.dot(rd), kin = rd.squaredNorm() - erd * erd;
    out.phi(row) = n - dc.distance;
    out.Jv(row) = erd;
    out.acc(row) = e.dot(rdd) + kin / n;
    const Eigen::Matrix3Xd Dr = P[0] - P[1], Drd = Vq[0] - Vq[1], Drdd = Aq[0] - Aq[1];
    const Eigen::Matrix3Xd Drd_v = Vv[0] - Vv[1], Drdd_v = Av[0] - Av[1];
    const Eigen::Matrix3d Pe = (Eigen::Matrix3d::Identity() - e * e.transpose()) / n;
    const Eigen::Matrix3Xd De = Pe * Dr;
    out.J.row(row) = e.transpose() * Dr;
    const Eigen::RowVectorXd dvel = rd.transpose() * De + e.transpose() * Drd;
    out.dJv_dq.row(row) = dvel;
    out.dacc_dq.row(row) = rdd.transpose() * De + e.transpose() * Drdd +
                           (2.0 * rd.transpose() * Drd - 2.0 * erd * dvel) / n -
                           (kin / (n * n)) * (e.transpose() * Dr);
    const Eigen::RowVectorXd dvel_v = e.transpose() * Drd_v;
    out.dacc_dv.row(row) =
        e.transpose() * Drdd_v + (2.0 * rd.transpose() * Drd_v - 2.0 * erd * dvel_v) / n;
    const double l = lambda(row);
    addJtForceDerivative(model, d, dc.frame_a, dc.point_a, l * e, out.dJtlambda_dq);
    addJtForceDerivative(model, d, dc.frame_b, dc.point_b, -l * e, out.dJtlambda_dq);
    out.dJtlambda_dq.noalias() += l * Dr.transpose() * De;
    ++row;
  }
}

void constraintForceDerivatives(const Model& model, DerivativeWorkspace& ws, const ConstraintSet& set,
                                const Eigen::VectorXd& q, const Eigen::VectorXd& lambda,
                                ConstraintDerivatives& out) {
  // constraintDerivatives' position-level rows only: point Jacobians instead of the point
  // kinematics' velocity and acceleration derivatives.
  auto& w = ws.impl();
  Data<double>& d = w.ddata;
  const int nv = model.nv, m = set.dim();
  forwardKinematics<double>(model, d, q);
  out.phi.resize(m);
  out.J.resize(m, nv);
  out.dJtlambda_dq.setZero(nv, nv);
  Eigen::Matrix3Xd P[2];
  for (auto& p : P) p.resize(3, nv);
  int row = 0;
  for (const PointContact& c : set.contacts) {
    const Eigen::Vector3d pt = c.point;
    pointJacobian<double>(model, d, c.frame, pt, P[0]);
    const Eigen::Vector3d p = pointPosition<double>(model, d, c.frame, pt);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      if (!c.axes[k]) continue;
      out.phi(row) = p(k) - c.anchor(k);
      out.J.row(row) = P[0].row(k);
      f(k) = lambda(row);
      ++row;
    }
    addJtForceDerivative(model, d, c.frame, c.point, f, out.dJtlambda_dq);
  }
  for (const DistanceConstraint& dc : set.distances) {
    const Eigen::Vector3d pa = dc.point_a, pb = dc.point_b;
    pointJacobian<double>(model, d, dc.frame_a, pa, P[0]);
    pointJacobian<double>(model, d, dc.frame_b, pb, P[1]);
    const Eigen::Vector3d r = pointPosition<double>(model, d, dc.frame_a, pa) - pointPosition<double>(model, d, dc.frame_b, pb);
    const double n = r.norm();
    const Eigen::Vector3d e = r / n;
    out.phi(row) = n - dc.distance;
    const Eigen::Matrix3Xd Dr = P[0] - P[1];
    const Eigen::Matrix3Xd De = (Eigen::Matrix3d::Identity() - e * e.transpose()) / n * Dr;
    out.J.row(row) = e.transpose() * Dr;
    const double l = lambda(row);
    addJtForceDerivative(model, d, dc.frame_a, dc.point_a, l * e, out.dJtlambda_dq);
    addJtForceDerivative(model, d, dc.frame_b, dc.point_b, -l * e, out.dJtlambda_dq);
    out.dJtlambda_dq.noalias() += l * Dr.transpose() * De;
    ++row;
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
