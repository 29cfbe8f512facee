// WalkingProblem: evaluation of the constraint blocks and their exact Jacobians.
#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <thread>

#include "romopt/control/swing_foot_spline.h"
#include "romopt/trajopt/walking_blocks.h"

namespace romopt::trajopt {

namespace mb = romopt::multibody;

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}
/// a ⊗ b = L(a) b, quaternions (x, y, z, w).
Eigen::Matrix4d quat_left(const Eigen::Vector4d& a) {
  Eigen::Matrix4d L;
  const Eigen::Vector3d v = a.head<3>();
  L.topLeftCorner<3, 3>() = a(3) * Eigen::Matrix3d::Identity() + skew(v);
  L.topRightCorner<3, 1>() = v;
  L.bottomLeftCorner<1, 3>() = -v.transpose();
  L(3, 3) = a(3);
  return L;
}
/// a ⊗ b = R(b) a.
Eigen::Matrix4d quat_right(const Eigen::Vector4d& b) {
  Eigen::Matrix4d R;
  const Eigen::Vector3d v = b.head<3>();
  R.topLeftCorner<3, 3>() = b(3) * Eigen::Matrix3d::Identity() - skew(v);
  R.topRightCorner<3, 1>() = v;
  R.bottomLeftCorner<1, 3>() = -v.transpose();
  R(3, 3) = b(3);
  return R;
}
Eigen::Vector4d conj(const Eigen::Vector4d& q) { return {-q(0), -q(1), -q(2), q(3)}; }

/// Column offset of input i of a block.
int col(const WalkingProblem::Block& b, int i) {
  int c = 0;
  for (int k = 0; k < i; ++k) c += b.inputs[k].size;
  return c;
}

}  // namespace

// M(q̂)v̇ + h(q̂, v) − B u − J(q̂)ᵀλ; with `jac` also its tangent derivatives: w.data.dtau_dq holds
// ∂/∂q (with −∂(Jᵀλ)/∂q folded in), w.data.dtau_dv ∂/∂v, w.data.M ∂/∂v̇, w.cd.J the contact Jacobian.
void WalkingProblem::dynamics_residual(Workspace& w, const Eigen::VectorXd& qh, const Eigen::VectorXd& v,
                                       const Eigen::VectorXd& vd, const Eigen::VectorXd& u, const Eigen::VectorXd& lam,
                                       bool jac, Eigen::VectorXd& vals) const {
  const auto& model = robot_->model();
  const Mat& B = robot_->spec().B;
  if (jac) {
    mb::rneaDerivatives<double>(model, w.data, qh, v, vd);
    mb::constraintForceDerivatives(model, w.dws, stance_set_, qh, lam, w.cd);
    vals = w.data.tau - B * u - w.cd.J.transpose() * lam;
    w.data.dtau_dq -= w.cd.dJtlambda_dq;
  } else {
    mb::rnea<double>(model, w.data, qh, v, vd);
    mb::computeConstraints<double>(model, w.data, stance_set_, w.cstance, qh);
    vals = w.data.tau - B * u - w.cstance.J.transpose() * lam;
  }
}

void WalkingProblem::eval_block(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                Eigen::MatrixXd* Jout) const {
  const bool jac = Jout != nullptr;
  Mat& J = jac ? *Jout : w.Jloc;
  vals.setZero(b.rows);
  if (jac) J.setZero(b.rows, b.cols);
  switch (b.kind) {
    case BlockKind::kLinear:
      return eval_linear(w, b, x, vals, J, jac);
    case BlockKind::kDynamics:
      return eval_dynamics(w, b, x, vals, J, jac);
    case BlockKind::kKinematics:
      return eval_kinematics(w, b, x, vals, J, jac);
    case BlockKind::kQuatNorm:
      return eval_unit_quaternion(w, b, x, vals, J, jac);
    case BlockKind::kRom:
      return eval_rom(w, b, x, vals, J, jac);
    case BlockKind::kColQ:
    case BlockKind::kColDynamics:
      return eval_collocation(w, b, x, vals, J, jac);
    case BlockKind::kColVelocity:
      return eval_collocation_velocity(w, b, x, vals, J, jac);
    case BlockKind::kImpact:
      return eval_impact(w, b, x, vals, J, jac);
    case BlockKind::kLanding:
      return eval_landing(w, b, x, vals, J, jac);
    case BlockKind::kClearance:
      return eval_clearance(w, b, x, vals, J, jac);
    case BlockKind::kSwingSpline:
      return eval_swing_spline(w, b, x, vals, J, jac);
    case BlockKind::kPeriodicQ:
      return eval_periodic(w, b, x, vals, J, jac);
  }
}

void WalkingProblem::eval_linear(Workspace& /*w*/, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                 Eigen::MatrixXd& J, bool jac) const {
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  Vec xin(b.cols);
  for (size_t i = 0; i < b.inputs.size(); ++i) xin.segment(col(b, i), b.inputs[i].size) = in(i);
  vals = b.A * xin + b.b;
  if (jac) J = b.A;
}

void WalkingProblem::eval_dynamics(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                   Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const auto& spec = robot_->spec();
  const int nq = model.nq, nv = model.nv;
  const Mat& B = spec.B;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q = in(0), v = in(1), vd = in(2), u = in(3), lam = in(4);
  const Vec qh = cmap_.normalized(q);
  dynamics_residual(w, qh, v, vd, u, lam, jac, vals);
  if (jac) {
    cmap_.apply_tangent_map(q, w.data.dtau_dq, J.block(0, col(b, 0), nv, nq));
    J.block(0, col(b, 1), nv, nv) = w.data.dtau_dv;
    J.block(0, col(b, 2), nv, nv) = w.data.M;
    J.block(0, col(b, 3), nv, B.cols()) = -B;
    J.block(0, col(b, 4), nv, m_stance_) = -w.cd.J.transpose();
  }
}

void WalkingProblem::eval_kinematics(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                     Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const int nq = model.nq, nv = model.nv;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q = in(0), v = in(1), vd = in(2);
  const Vec qh = cmap_.normalized(q);
  const int m = m_stance_;
  if (jac) {
    mb::constraintDerivatives(model, w.dws, stance_set_, qh, v, vd, Vec::Zero(m), w.cd);
    vals << w.cd.phi, w.cd.Jv, w.cd.acc;
    cmap_.apply_tangent_map(q, w.cd.J, J.block(0, 0, m, nq));
    cmap_.apply_tangent_map(q, w.cd.dJv_dq, J.block(m, 0, m, nq));
    J.block(m, nq, m, nv) = w.cd.J;
    cmap_.apply_tangent_map(q, w.cd.dacc_dq, J.block(2 * m, 0, m, nq));
    J.block(2 * m, nq, m, nv) = w.cd.dacc_dv;
    J.block(2 * m, nq + nv, m, nv) = w.cd.J;
  } else {
    mb::computeConstraints<double>(model, w.data, stance_set_, w.cstance, qh, v);
    vals << w.cstance.phi, w.cstance.J * v, w.cstance.J * vd + w.cstance.Jdotv;
  }
}

void WalkingProblem::eval_unit_quaternion(Workspace& /*w*/, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                          Eigen::MatrixXd& J, bool jac) const {
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q = in(0);
  vals(0) = q.segment<4>(3).squaredNorm() - 1.0;
  if (jac) J.block(0, 3, 1, 4) = 2.0 * q.segment<4>(3).transpose();
}

void WalkingProblem::eval_rom(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                              Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const int nq = model.nq, nv = model.nv;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q = in(0), v = in(1), vd = in(2), tau = in(3);
  const Vec qh = cmap_.normalized(q);
  w.signals->motion(qh, v, vd, w.sm);
  rom_->embed_motion(w.sm.s, w.sm.sd, w.sm.sdd, w.em);
  const rom::RomEmbeddingMotion& em = w.em;
  const rom::RomDynamicsDerivatives dd = rom_->ydd_derivatives(em.y, em.ydot, tau);
  vals = em.yddot - dd.ydd;
  if (jac) {
    const SignalMotion& s = w.sm;
    const Mat dy_dq = em.J * s.ds_dq;  // = ∂ẏ/∂v = ∂ÿ/∂v̇
    const Mat dyd_dq = em.dydot_ds * s.ds_dq + em.J * s.dsd_dq;
    const Mat dydd_dq = em.dyddot_ds * s.ds_dq + em.dyddot_dsdot * s.dsd_dq + em.J * s.dsdd_dq;
    const Mat dydd_dv = em.dyddot_dsdot * s.ds_dq + em.J * s.dsdd_dv;
    cmap_.apply_tangent_map(q, dydd_dq - dd.d_y * dy_dq - dd.d_ydot * dyd_dq, J.block(0, col(b, 0), b.rows, nq));
    J.block(0, col(b, 1), b.rows, nv) = dydd_dv - dd.d_ydot * dy_dq;
    J.block(0, col(b, 2), b.rows, nv) = dy_dq;
    if (b.inputs[3].size > 0) J.block(0, col(b, 3), b.rows, b.inputs[3].size) = -dd.d_tau;
  }
}

void WalkingProblem::eval_collocation(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                      Eigen::MatrixXd& J, bool jac) const {
  // g(x) = F(z(x)): F at the collocation point, ∂g/∂x = ∂F/∂z · ∂z/∂x
  collocation_point(w, b, x, w.z, jac ? &w.A : nullptr);
  eval_block(w, inner_blocks_[b.inner], w.z, vals, jac ? &w.Jz : nullptr);
  if (jac) J.noalias() = w.Jz * w.A;
}

void WalkingProblem::eval_collocation_velocity(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                               Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const int nq = model.nq, nv = model.nv;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q = in(0), qd = in(1), v = in(2), gamma = in(3);
  Vec V;
  cmap_.velocity_from_rate(q, qd, V, jac ? &w.dV_dq : nullptr, jac ? &w.dV_dqd : nullptr);
  const Vec qh = cmap_.normalized(q);
  if (jac) {
    mb::constraintForceDerivatives(model, w.dws, stance_set_, qh, gamma, w.cd);
    vals = V - v - w.cd.J.transpose() * gamma;
    cmap_.apply_tangent_map(q, -w.cd.dJtlambda_dq, J.block(0, col(b, 0), nv, nq));
    J.block(0, col(b, 0), nv, nq) += w.dV_dq;
    J.block(0, col(b, 1), nv, nq) = w.dV_dqd;
    J.block(0, col(b, 2), nv, nv) = -Mat::Identity(nv, nv);
    J.block(0, col(b, 3), nv, m_stance_) = -w.cd.J.transpose();
  } else {
    mb::computeConstraints<double>(model, w.data, stance_set_, w.cstance, qh);
    vals = V - v - w.cstance.J.transpose() * gamma;
  }
}

void WalkingProblem::eval_impact(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                 Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const int nq = model.nq, nv = model.nv;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q = in(0), vm = in(1), vp = in(2), Lam = in(3);
  const Vec qh = cmap_.normalized(q);
  const Vec dv = vp - vm;
  const int m = m_impact_;
  if (jac) {
    mb::rneaDerivatives<double>(model, w.data, qh, Vec::Zero(nv), Vec::Zero(nv));
    const Mat dg = w.data.dtau_dq;
    const Vec g0 = w.data.tau;
    mb::rneaDerivatives<double>(model, w.data, qh, Vec::Zero(nv), dv);
    mb::constraintDerivatives(model, w.dws, impact_set_, qh, vp, Vec::Zero(nv), Lam, w.cd);
    vals.head(nv) = (w.data.tau - g0) - w.cd.J.transpose() * Lam;
    vals.tail(m) = w.cd.Jv;
    cmap_.apply_tangent_map(q, w.data.dtau_dq - dg - w.cd.dJtlambda_dq, J.block(0, col(b, 0), nv, nq));
    J.block(0, col(b, 1), nv, nv) = -w.data.M;
    J.block(0, col(b, 2), nv, nv) = w.data.M;
    J.block(0, col(b, 3), nv, m) = -w.cd.J.transpose();
    cmap_.apply_tangent_map(q, w.cd.dJv_dq, J.block(nv, col(b, 0), m, nq));
    J.block(nv, col(b, 2), m, nv) = w.cd.J;
  } else {
    mb::crba<double>(model, w.data, qh);
    mb::computeConstraints<double>(model, w.data, impact_set_, w.cimpact, qh);
    vals.head(nv) = w.data.M * dv - w.cimpact.J.transpose() * Lam;
    vals.tail(m) = w.cimpact.J * vp;
  }
}

void WalkingProblem::eval_landing(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                  Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const int nq = model.nq;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q = in(0);
  const Vec qh = cmap_.normalized(q);
  mb::computeConstraints<double>(model, w.data, landing_set_, w.clanding, qh);
  vals = w.clanding.phi;
  if (jac) {
    J.resize(w.clanding.J.rows(), nq);
    cmap_.apply_tangent_map(q, w.clanding.J, J);
  }
}

void WalkingProblem::eval_clearance(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                    Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const auto& spec = robot_->spec();
  const int nv = model.nv;
  Mat& T = w.T;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q = in(0);
  const Vec qh = cmap_.normalized(q);
  const auto& foot = spec.feet[swing_foot_];
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : foot.points) c += p.point / static_cast<double>(foot.points.size());
  const Vec z = Vec::Zero(nv);
  mb::pointDerivatives(model, w.dws, model.frameId(foot.frame), c, qh, z, z, w.pd);
  const Eigen::Vector3d n = geometry_.normal();
  vals(0) = n.dot(w.pd.p);
  if (jac) {
    cmap_.tangent_map(q, T);
    J = n.transpose() * w.pd.dp_dq * T;
  }
}

void WalkingProblem::eval_swing_spline(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                       Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const auto& spec = robot_->spec();
  const int nq = model.nq, nv = model.nv;
  Mat& T = w.T;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  // p_sw(q_k) − (a p_sw(q₀) + b p₁ + c h n), p₁ = the landing spot (mean of the landing
  // anchors), rows: world x, y, z (x, z for a planar base).
  const Vec q0 = in(0), qk = in(1);
  const auto& foot = spec.feet[swing_foot_];
  const int fid = model.frameId(foot.frame);
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();
  for (const auto& pt : foot.points) c += pt.point / static_cast<double>(foot.points.size());
  for (const auto& a : geometry_.landing_anchors) p1 += a / static_cast<double>(geometry_.landing_anchors.size());
  const control::SplineWeights wt = control::swing_foot_spline_weights(b.index * h_, task_.duration).p;
  const Eigen::Vector3d n = geometry_.normal();
  const bool planar = spec.base_type == robot::BaseType::kPlanar;
  const int axes[3] = {0, planar ? 2 : 1, 2};
  Eigen::Vector3d p[2];
  Eigen::Matrix3Xd Jp[2];
  const Vec* qs[2] = {&q0, &qk};
  for (int i = 0; i < 2; ++i) {
    const Vec qh = cmap_.normalized(*qs[i]);
    mb::forwardKinematics<double>(model, w.data, qh);
    p[i] = mb::pointPosition<double>(model, w.data, fid, c);
    if (jac) {
      Jp[i].resize(3, nv);
      mb::pointJacobian<double>(model, w.data, fid, c, Jp[i]);
    }
  }
  const Eigen::Vector3d r = p[1] - (wt.a * p[0] + wt.b * p1 + (wt.c * options_.swing_spline.height) * n);
  for (int i = 0; i < b.rows; ++i) vals(i) = r(axes[i]);
  if (jac) {
    for (int i = 0; i < 2; ++i) {
      cmap_.tangent_map(*qs[i], T);
      const Mat D = (i == 0 ? -wt.a : 1.0) * (Jp[i] * T);
      for (int row = 0; row < b.rows; ++row) J.block(row, col(b, i), 1, nq) = D.row(axes[row]);
    }
  }
}

void WalkingProblem::eval_periodic(Workspace& /*w*/, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals,
                                   Eigen::MatrixXd& J, bool jac) const {
  const auto& model = robot_->model();
  const auto& spec = robot_->spec();
  const int nq = model.nq;
  auto in = [&](int i) -> Vec { return b.inputs[i].of(x); };
  const Vec q0 = in(0), qn = in(1);
  const Eigen::Quaterniond Qt(geometry_.R_task);
  const Eigen::Vector4d qt(Qt.x(), Qt.y(), Qt.z(), Qt.w());
  Vec t = qn;
  t.head<3>() = geometry_.R_task.transpose() * (qn.head<3>() - geometry_.d);
  const Eigen::Matrix4d Lc = quat_left(conj(qt));
  t.segment<4>(3) = Lc * Eigen::Vector4d(qn.segment<4>(3));
  const Mat P = spec.mirror_q.matrix();
  const Vec qm = P * t;
  const Eigen::Vector4d a = q0.segment<4>(3), bq = qm.segment<4>(3);
  const int nj = nq - 7;
  vals.head<3>() = q0.head<3>() - qm.head<3>();
  vals.segment<3>(3) = 2.0 * (quat_left(conj(a)) * bq).head<3>();
  vals.tail(nj) = q0.tail(nj) - qm.tail(nj);
  if (jac) {
    Mat dt = Mat::Identity(nq, nq);
    dt.block<3, 3>(0, 0) = geometry_.R_task.transpose();
    dt.block<4, 4>(3, 3) = Lc;
    const Mat dqm = P * dt;  // ∂q_m/∂q_{N−1}
    const int c1 = col(b, 1);
    J.block<3, 3>(0, 0).setIdentity();
    J.block(0, c1, 3, nq) = -dqm.topRows(3);
    const Eigen::Matrix4d C = Eigen::Vector4d(-1, -1, -1, 1).asDiagonal();
    J.block(3, 3, 3, 4) = 2.0 * (quat_right(bq) * C).topRows<3>();
    J.block(3, c1, 3, nq) = 2.0 * quat_left(conj(a)).topRows<3>() * dqm.middleRows(3, 4);
    J.block(6, 7, nj, nj).setIdentity();
    J.block(6, c1, nj, nq) = -dqm.bottomRows(nj);
  }
}


// Hermite–Simpson collocation point of interval [k, k+1] (inputs [q v v̇ q' v' v̇' ...]):
//   q_c = (q + q')/2 + h/8 (q̇ − q̇'),  q̇ = N(q) v (ConfigurationMap::rate),
//   v_c = (v + v')/2 + h/8 (v̇ − v̇'),
// kColQ:        z = [q_c, q̇_c, v_c, γ],  q̇_c = −3/(2h) (q − q') − (q̇ + q̇')/4 (the interpolant's rate)
// kColDynamics: z = [q_c, v_c, v̇_c, u_c, λ_c], u_c = (u + u')/2.
// A = ∂z/∂x: z is linear in x but for q̇ = N(q) v (bilinear in the base quaternion and v).
void WalkingProblem::collocation_point(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& z,
                                       Eigen::SparseMatrix<double>* A) const {
  const int nq = cmap_.nq(), nv = cmap_.nv();
  auto in = [&](int i) { return b.inputs[i].of(x); };
  const double h = h_;
  const bool jac = A != nullptr;
  cmap_.rate(in(0), in(1), w.qdot, jac ? &w.Dq : nullptr, jac ? &w.Dv : nullptr);
  cmap_.rate(in(3), in(4), w.qdot2, jac ? &w.Dq2 : nullptr, jac ? &w.Dv2 : nullptr);
  const Block& f = inner_blocks_[b.inner];
  z.resize(f.cols);
  z.head(nq) = 0.5 * (in(0) + in(3)) + h / 8 * (w.qdot - w.qdot2);
  const bool colq = b.kind == BlockKind::kColQ;
  const int vrow = colq ? 2 * nq : nq;  // v_c's first row in z
  z.segment(vrow, nv) = 0.5 * (in(1) + in(4)) + h / 8 * (in(2) - in(5));
  if (colq) {
    z.segment(nq, nq) = -1.5 / h * (in(0) - in(3)) - 0.25 * (w.qdot + w.qdot2);
    z.segment(2 * nq + nv, b.inputs[6].size) = in(6);
  } else {
    const int nu = b.inputs[6].size;
    z.segment(nq + nv, nv) = in(8);
    z.segment(nq + 2 * nv, nu) = 0.5 * (in(6) + in(7));
    z.segment(nq + 2 * nv + nu, b.inputs[9].size) = in(9);
  }
  if (!jac) return;
  auto& t = w.triplets;
  t.clear();
  auto dense = [&](int zr, int input, const Eigen::MatrixXd& M, double s, double diag) {
    const int c0 = col(b, input);
    for (int j = 0; j < M.cols(); ++j)
      for (int i = 0; i < M.rows(); ++i) {
        const double v = s * M(i, j) + (i == j ? diag : 0.0);
        if (v != 0.0) t.emplace_back(zr + i, c0 + j, v);
      }
  };
  auto identity = [&](int zr, int input, double s) {
    const int c0 = col(b, input);
    for (int i = 0; i < b.inputs[input].size; ++i) t.emplace_back(zr + i, c0 + i, s);
  };
  dense(0, 0, w.Dq, h / 8, 0.5);
  dense(0, 1, w.Dv, h / 8, 0.0);
  dense(0, 3, w.Dq2, -h / 8, 0.5);
  dense(0, 4, w.Dv2, -h / 8, 0.0);
  identity(vrow, 1, 0.5);
  identity(vrow, 2, h / 8);
  identity(vrow, 4, 0.5);
  identity(vrow, 5, -h / 8);
  if (colq) {
    dense(nq, 0, w.Dq, -0.25, -1.5 / h);
    dense(nq, 1, w.Dv, -0.25, 0.0);
    dense(nq, 3, w.Dq2, -0.25, 1.5 / h);
    dense(nq, 4, w.Dv2, -0.25, 0.0);
    identity(2 * nq + nv, 6, 1.0);
  } else {
    const int nu = b.inputs[6].size;
    identity(nq + nv, 8, 1.0);
    identity(nq + 2 * nv, 6, 0.5);
    identity(nq + 2 * nv, 7, 0.5);
    identity(nq + 2 * nv + nu, 9, 1.0);
  }
  A->resize(f.cols, b.cols);
  A->setFromTriplets(t.begin(), t.end());
}

void WalkingProblem::evaluate(const Eigen::VectorXd& x, bool with_jacobian) const {
  Workspace& w = *ws_;
  if (with_jacobian ? (w.j_valid && w.x_j.size() == x.size() && w.x_j == x)
                    : (w.g_valid && w.x_g.size() == x.size() && w.x_g == x))
    return;
  w.g.resize(m_);
  if (with_jacobian) w.jac.resize(pattern_.nnz());
  // Each block writes only its own rows of g and its own Jacobian entries.
  std::atomic<bool> ok{true};
  Vec& g = w.g;
  Vec& jac = w.jac;
  for_each_block([&](Workspace& tw, int i) {
    if (!ok.load(std::memory_order_relaxed)) return;
    const Block& b = blocks_[i];
    Vec& vals = tw.vals;
    Mat& J = tw.Jloc;
    try {
      eval_block(tw, b, x, vals, with_jacobian ? &J : nullptr);
    } catch (const std::exception&) {
      ok = false;
      return;
    }
    if (!vals.allFinite() || (with_jacobian && !J.allFinite())) {
      ok = false;
      return;
    }
    g.segment(b.row, b.rows) = vals;
    if (with_jacobian)
      for (size_t p = 0; p < b.pattern.size(); ++p) jac(b.nnz_offset + p) = J(b.pattern[p].first, b.pattern[p].second);
  });
  w.ok = ok;
  if (!w.ok) return;
  w.x_g = x;
  w.g_valid = true;
  if (with_jacobian) {
    w.x_j = x;
    w.j_valid = true;
  }
}

std::vector<Eigen::Triplet<double>> WalkingProblem::rom_parameter_jacobian(const Eigen::VectorXd& x) const {
  std::vector<Eigen::Triplet<double>> out;
  if (!rom_) return out;
  Workspace& w = *ws_;
  const rom::Rom& r = *rom_;
  const bool train_e = r.trainable() == rom::Trainable::kBoth;
  for (const Block& b : blocks_) {
    if (b.kind != BlockKind::kRom) continue;
    const Vec q = b.inputs[0].of(x), v = b.inputs[1].of(x), vd = b.inputs[2].of(x), tau = b.inputs[3].of(x);
    signals_->motion(cmap_.normalized(q), v, vd, w.sm);
    r.embed_motion(w.sm.s, w.sm.sd, w.sm.sdd, w.em);
    const rom::RomDynamicsDerivatives dd = r.ydd_derivatives(w.em.y, w.em.ydot, tau);
    const int ny = r.n_y();
    for (int i = 0; i < ny; ++i)
      for (int j = 0; j < r.n_phi_d(); ++j)
        if (dd.phi_d(j) != 0.0) out.emplace_back(b.row + i, r.theta_d_index(i, j), -dd.phi_d(j));
    if (!train_e) continue;
    // ∂g/∂Θe needs every embedding feature's motion, not only the active ones embed_motion uses
    r.embedding_basis().basis->motion(w.sm.s, w.sm.sd, w.sm.sdd, w.em.phi);
    const rom::BasisMotion& bm = w.em.phi;
    for (int i = 0; i < ny; ++i)
      for (int j = 0; j < r.n_phi_e(); ++j)
        for (int l = 0; l < ny; ++l) {
          const double val = (l == i ? bm.phiddot(j) : 0.0) - dd.d_y(l, i) * bm.phi(j) - dd.d_ydot(l, i) * bm.phidot(j);
          if (val != 0.0) out.emplace_back(b.row + l, r.theta_e_index(i, j), val);
        }
  }
  return out;
}

void WalkingProblem::set_threads(int n) {
  threads_ = std::max(1, n);
  thread_ws_.clear();
  for (int t = 1; t < threads_; ++t) {
    auto w = std::make_unique<Workspace>(robot_->model(), stance_set_, impact_set_, landing_set_);
    if (signals_) {
      w->own_signals = std::make_unique<EmbeddingSignals>(*robot_, signals_->signals(), signals_->stance_foot(),
                                                          "rom/embedding_signals");
      w->signals = w->own_signals.get();
    }
    thread_ws_.push_back(std::move(w));
  }
}

void WalkingProblem::for_each_block(const std::function<void(Workspace&, int)>& f) const {
  const int nb = static_cast<int>(blocks_.size());
  const int nt = std::min(threads_, nb);
  if (nt <= 1) {
    for (int i = 0; i < nb; ++i) f(*ws_, i);
    return;
  }
  // Threads are started per call (none outlives it, so a later fork() is safe); which thread
  // evaluates which block does not change any value.
  std::atomic<int> next{0};
  auto work = [&](Workspace& w) {
    for (int i = next++; i < nb; i = next++) f(w, i);
  };
  std::vector<std::thread> pool;
  pool.reserve(nt - 1);
  for (int t = 0; t + 1 < nt; ++t) pool.emplace_back(work, std::ref(*thread_ws_[t]));
  work(*ws_);
  for (auto& th : pool) th.join();
}

}  // namespace romopt::trajopt
