#pragma once
// Implementation of dynamics.h (included by it). World-frame recursions (Pinocchio-style):
// all spatial quantities are expressed in the world frame at the world origin, so composite
// inertias add without transforms and Jacobian columns are data.J.

namespace romopt::multibody {

namespace internal {

/// Body i's inertia about the world origin into (m, h, I).
template <class S>
inline void worldInertia(const Model& model, const Data<S>& data, int i, S& m, Vector3<S>& h,
                         Matrix3<S>& I) {
  const Body& b = model.bodies[i];
  m = S(b.mass);
  const Matrix3<S>& R = data.oR[i];
  const Vector3<S> c = data.op[i] + R * castV<S>(b.com);
  h = m * c;
  I.noalias() = R * castM<S>(b.inertia_com) * R.transpose();
  const S cc = c.squaredNorm();
  I.noalias() -= m * (c * c.transpose());
  I.diagonal().array() += m * cc;
}

/// CRBA on placements already computed.
template <class S>
void crbaNoFk(const Model& model, Data<S>& data) {
  const int nb = model.nbodies();
  data.M.setZero();
  for (int i = 0; i < nb; ++i) worldInertia(model, data, i, data.mc[i], data.hc[i], data.Ic[i]);
  for (int i = nb - 1; i >= 0; --i) {
    const Body& b = model.bodies[i];
    for (int c = b.idx_v; c < b.idx_v + b.nv; ++c) {
      const Vector6<S> F = applyInertia<S>(data.mc[i], data.hc[i], data.Ic[i], data.J.col(c));
      for (int r = b.idx_v; r < b.idx_v + b.nv; ++r) data.M(r, c) = data.J.col(r).dot(F);
      for (int k = b.parent; k >= 0; k = model.bodies[k].parent) {
        const Body& bk = model.bodies[k];
        for (int r = bk.idx_v; r < bk.idx_v + bk.nv; ++r) {
          const S x = data.J.col(r).dot(F);
          data.M(r, c) = x;
          data.M(c, r) = x;
        }
      }
    }
    if (b.parent >= 0) {
      data.mc[b.parent] += data.mc[i];
      data.hc[b.parent] += data.hc[i];
      data.Ic[b.parent] += data.Ic[i];
    }
  }
  for (int k = 0; k < model.nv; ++k) data.M(k, k) += S(model.v_armature[k]);
}

/// RNEA on placements, velocities and accelerations already computed (data.oa without
/// gravity); writes data.f (subtree forces) and `out`. `a` may be null (a = 0).
template <class S>
void rneaNoFk(const Model& model, Data<S>& data, const Eigen::Ref<const VectorX<S>>& v,
              const Eigen::Ref<const VectorX<S>>* a, VectorX<S>& out) {
  const int nb = model.nbodies();
  Vector6<S> g6;
  g6 << castV<S>(model.gravity), S(0), S(0), S(0);
  for (int i = 0; i < nb; ++i) {
    S m;
    Vector3<S> h;
    Matrix3<S> I;
    worldInertia(model, data, i, m, h, I);
    const Vector6<S> agf = data.oa[i] - g6;
    const Vector6<S> mom = applyInertia<S>(m, h, I, data.ov[i]);
    data.f[i] = applyInertia<S>(m, h, I, agf) + crossForce<S>(data.ov[i], mom);
  }
  for (int i = nb - 1; i >= 0; --i) {
    const Body& b = model.bodies[i];
    for (int c = b.idx_v; c < b.idx_v + b.nv; ++c) out(c) = data.J.col(c).dot(data.f[i]);
    if (b.parent >= 0) data.f[b.parent] += data.f[i];
  }
  for (int k = 0; k < model.nv; ++k) {
    out(k) += S(model.v_damping[k]) * v(k);
    if (a) out(k) += S(model.v_armature[k]) * (*a)(k);
  }
}

}  // namespace internal

template <class S>
const MatrixX<S>& crba(const Model& model, Data<S>& data, VecIn<S> q) {
  internal::fkPlacements<S>(model, data, q);
  internal::crbaNoFk(model, data);
  return data.M;
}

template <class S>
const VectorX<S>& rnea(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v, VecIn<S> a) {
  internal::fkPlacements<S>(model, data, q);
  const Eigen::Ref<const VectorX<S>> ar(a);
  internal::fkVelocities<S>(model, data, v, &ar);
  internal::rneaNoFk<S>(model, data, v, &ar, data.tau);
  return data.tau;
}

template <class S>
const VectorX<S>& bias(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v) {
  internal::fkPlacements<S>(model, data, q);
  internal::fkVelocities<S>(model, data, v, nullptr);
  internal::rneaNoFk<S>(model, data, v, nullptr, data.nle);
  return data.nle;
}

template <class S>
const VectorX<S>& gravity(const Model& model, Data<S>& data, VecIn<S> q) {
  const VectorX<S> zero = VectorX<S>::Zero(model.nv);
  return bias<S>(model, data, q, zero);
}

template <class S>
const VectorX<S>& forwardDynamics(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v,
                                  VecIn<S> tau) {
  internal::fkPlacements<S>(model, data, q);
  internal::fkVelocities<S>(model, data, v, nullptr);
  internal::rneaNoFk<S>(model, data, v, nullptr, data.nle);
  internal::crbaNoFk(model, data);
  data.llt.compute(data.M);
  data.ddq = tau - data.nle;
  data.llt.solveInPlace(data.ddq);
  return data.ddq;
}

}  // namespace romopt::multibody
