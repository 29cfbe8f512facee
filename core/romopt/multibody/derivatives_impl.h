#pragma once
// Implementation of the analytical dynamics derivatives of derivatives.h (included by it).
//
// World-frame derivation (all spatial quantities in the world frame): perturbing joint j along
// its motion subspace column s moves every body of subtree(j) rigidly by the screw s, so a
// body-fixed world quantity X changes by s × X; velocities and accelerations change by that
// minus the part carried by the parent p = λ(j):
//   dv_i = s × (v_i − v_p),   da'_i = s × a'_i − s × a'_p − (s × v_p) × (v_i − v_p).
// With w = s × v_p, ψ = s × a'_p − w × v_p, u = (v_p + v_j) × s, the composite inertia Yc_k,
// the composite sum of inertia variations Bc_k (B_i x = v_i ×* Y_i x − Y_i (v_i × x)), the
// composite momentum H_k and D_k x = Bc_k x + x ×* H_k:
//   rows k ⪰ j:  ∂τ_k/∂q_j = −S_kᵀ (Yc_k ψ + D_k w),   ∂τ_k/∂v_j = S_kᵀ (D_k s + Yc_k u)
//   rows k ≺ j:  ∂τ_k/∂q_j = S_kᵀ (s ×* F_j − Yc_j ψ − D_j w),  ∂τ_k/∂v_j = S_kᵀ (D_j s + Yc_j u)
// (F_j the subtree force), and zero elsewhere. S_kᵀ D_k x = (Bc_k S_k − S_k ×* H_k) · x.

namespace romopt::multibody {

template <class S>
void rneaDerivatives(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v, VecIn<S> a) {
  using internal::applyInertia;
  using internal::crossForce;
  using internal::crossMotion;
  internal::fkPlacements<S>(model, data, q);
  const Eigen::Ref<const VectorX<S>> ar(a);
  internal::fkVelocities<S>(model, data, v, &ar);
  const int nb = model.nbodies();
  Vector6<S> g6;
  g6 << internal::castV<S>(model.gravity), S(0), S(0), S(0);
  for (int i = 0; i < nb; ++i) {
    S& m = data.mc[i];
    Vector3<S>& h = data.hc[i];
    Matrix3<S>& I = data.Ic[i];
    internal::worldInertia(model, data, i, m, h, I);
    const Vector6<S>& vi = data.ov[i];
    data.hm[i] = applyInertia<S>(m, h, I, vi);
    data.f[i] = applyInertia<S>(m, h, I, Vector6<S>(data.oa[i] - g6)) +
                crossForce<S>(vi, data.hm[i]);
    // inertia variation B x = v ×* (Y x) − Y (v × x) in closed form (symmetric):
    // B = [0, [g]×; −[g]×, X + Xᵀ − (h vᵀ + v hᵀ) + 2 (v·h) 1], g = h × ω − m v, X = [ω]× I.
    Matrix6<S>& B = data.Bc[i];
    const Vector3<S> vl = vi.template head<3>(), wi = vi.template tail<3>();
    const Vector3<S> g = h.cross(wi) - m * vl;
    const Matrix3<S> Sg = internal::skew<S>(g);
    const Matrix3<S> X = internal::skew<S>(wi) * I;
    B.template topLeftCorner<3, 3>().setZero();
    B.template topRightCorner<3, 3>() = Sg;
    B.template bottomLeftCorner<3, 3>() = -Sg;
    Matrix3<S> Baa = X + X.transpose();
    Baa.noalias() -= h * vl.transpose() + vl * h.transpose();
    Baa.diagonal().array() += S(2) * vl.dot(h);
    B.template bottomRightCorner<3, 3>() = Baa;
  }
  data.dtau_dq.setZero();
  data.dtau_dv.setZero();
  data.M.setZero();
  for (int i = nb - 1; i >= 0; --i) {
    const Body& b = model.bodies[i];
    const int p = b.parent;
    const int c0 = b.idx_v, c1 = b.idx_v + b.nv;
    const Body& last = model.bodies[b.subtree_end - 1];
    const int r1 = last.idx_v + last.nv;  // subtree rows are [c0, r1)
    const S& mc = data.mc[i];
    const Vector3<S>& hc = data.hc[i];
    const Matrix3<S>& Ic = data.Ic[i];
    const Matrix6<S>& Bc = data.Bc[i];
    const Vector6<S>& H = data.hm[i];
    const Vector6<S>& F = data.f[i];
    for (int c = c0; c < c1; ++c) {
      const Vector6<S> s = data.J.col(c);
      data.P.col(c) = applyInertia<S>(mc, hc, Ic, s);
      data.Q.col(c) = Bc * s - crossForce<S>(s, H);
      data.tau(c) = s.dot(F);
    }
    Vector6<S> vp, agp;
    if (p >= 0) {
      vp = data.ov[p];
      agp = data.oa[p] - g6;
    } else {
      vp.setZero();
      agp = -g6;
    }
    const Vector6<S> vpj = vp + data.ov[i];
    for (int c = c0; c < c1; ++c) {
      const Vector6<S> s = data.J.col(c);
      const Vector6<S> w = crossMotion<S>(s, vp);
      const Vector6<S> psi = crossMotion<S>(s, agp) - crossMotion<S>(w, vp);
      const Vector6<S> u = crossMotion<S>(vpj, s);
      for (int r = c0; r < r1; ++r) {
        data.dtau_dq(r, c) = -data.P.col(r).dot(psi) - data.Q.col(r).dot(w);
        data.dtau_dv(r, c) = data.Q.col(r).dot(s) + data.P.col(r).dot(u);
        const S mrc = data.P.col(r).dot(s);
        data.M(r, c) = mrc;
        data.M(c, r) = mrc;
      }
      if (p < 0) continue;
      const Vector6<S> Phi = crossForce<S>(s, F) - applyInertia<S>(mc, hc, Ic, psi) -
                             (Bc * w + crossForce<S>(w, H));
      const Vector6<S> Psi = Bc * s + crossForce<S>(s, H) + applyInertia<S>(mc, hc, Ic, u);
      const Vector6<S> Ys = data.P.col(c);
      for (int k = p; k >= 0; k = model.bodies[k].parent) {
        const Body& bk = model.bodies[k];
        for (int r = bk.idx_v; r < bk.idx_v + bk.nv; ++r) {
          const auto Sr = data.J.col(r);
          data.dtau_dq(r, c) = Sr.dot(Phi);
          data.dtau_dv(r, c) = Sr.dot(Psi);
          const S mrc = Sr.dot(Ys);
          data.M(r, c) = mrc;
          data.M(c, r) = mrc;
        }
      }
    }
    if (p >= 0) {
      data.mc[p] += mc;
      data.hc[p] += hc;
      data.Ic[p] += Ic;
      data.Bc[p] += Bc;
      data.hm[p] += H;
      data.f[p] += F;
    }
  }
  for (int k = 0; k < model.nv; ++k) {
    const S d(model.v_damping[k]), arm(model.v_armature[k]);
    data.tau(k) += d * v(k) + arm * a(k);
    data.dtau_dv(k, k) += d;
    data.M(k, k) += arm;
  }
}

template <class S>
void forwardDynamicsDerivatives(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v,
                                VecIn<S> tau) {
  forwardDynamics<S>(model, data, q, v, tau);
  rneaDerivatives<S>(model, data, q, v, data.ddq);
  data.ddq_dq = -data.dtau_dq;
  data.llt.solveInPlace(data.ddq_dq);
  data.ddq_dv = -data.dtau_dv;
  data.llt.solveInPlace(data.ddq_dv);
  data.ddq_dtau.setIdentity();
  data.llt.solveInPlace(data.ddq_dtau);
}

}  // namespace romopt::multibody
