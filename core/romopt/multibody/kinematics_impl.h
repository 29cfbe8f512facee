#pragma once
// Implementation of kinematics.h (included by it).
#include <cassert>

#include "romopt/multibody/spatial.h"

namespace romopt::multibody {

namespace internal {

template <class S>
inline Matrix3<S> castM(const Eigen::Matrix3d& m) {
  return m.template cast<S>();
}
template <class S>
inline Vector3<S> castV(const Eigen::Vector3d& v) {
  return v.template cast<S>();
}

/// Placements and motion subspaces.
template <class S>
void fkPlacements(const Model& model, Data<S>& data, const Eigen::Ref<const VectorX<S>>& q) {
  assert(q.size() == model.nq);
  const int nb = model.nbodies();
  for (int i = 0; i < nb; ++i) {
    const Body& b = model.bodies[i];
    if (b.type == JointType::kFreeFlyer) {
      const Matrix3<S> R = quatToRotation<S>(q(b.idx_q + 3), q(b.idx_q + 4), q(b.idx_q + 5),
                                             q(b.idx_q + 6));
      const Vector3<S> p = q.template segment<3>(b.idx_q);
      data.oR[i] = R;
      data.op[i] = p;
      for (int k = 0; k < 3; ++k) {
        const Vector3<S> e = R.col(k);
        data.J.col(b.idx_v + k) << e, S(0), S(0), S(0);
        data.J.col(b.idx_v + 3 + k) << p.cross(e), e;
      }
      continue;
    }
    Matrix3<S> Rj;
    Vector3<S> pj;
    if (b.parent < 0) {
      Rj = castM<S>(b.R_parent);
      pj = castV<S>(b.p_parent);
    } else {
      const Matrix3<S>& Rp = data.oR[b.parent];
      Rj.noalias() = Rp * castM<S>(b.R_parent);
      pj = data.op[b.parent];
      pj.noalias() += Rp * castV<S>(b.p_parent);
    }
    const S qi = q(b.idx_q);
    const Vector3<S> aw = Rj * castV<S>(b.axis);
    if (b.type == JointType::kRevolute) {
      data.oR[i].noalias() = Rj * axisRotation<S>(b.axis, qi);
      data.op[i] = pj;
      data.J.col(b.idx_v) << pj.cross(aw), aw;
    } else {  // prismatic
      data.oR[i] = Rj;
      data.op[i] = pj + aw * qi;
      data.J.col(b.idx_v) << aw, S(0), S(0), S(0);
    }
  }
}

template <class S>
void fkVelocities(const Model& model, Data<S>& data, const Eigen::Ref<const VectorX<S>>& v,
                  const Eigen::Ref<const VectorX<S>>* a) {
  const int nb = model.nbodies();
  for (int i = 0; i < nb; ++i) {
    const Body& b = model.bodies[i];
    const auto Ji = data.J.middleCols(b.idx_v, b.nv);
    const Vector6<S> vj = Ji * v.segment(b.idx_v, b.nv);
    if (b.parent < 0) {
      data.ov[i] = vj;
      data.oa[i].setZero();
    } else {
      data.ov[i] = data.ov[b.parent] + vj;
      data.oa[i] = data.oa[b.parent];
      if (b.type != JointType::kFreeFlyer) data.oa[i] += crossMotion<S>(data.ov[i], vj);
    }
    if (a) data.oa[i].noalias() += Ji * a->segment(b.idx_v, b.nv);
  }
}

/// Body point expressed in the body frame for a point of a frame.
inline Eigen::Vector3d framePointInBody(const Model& model, int frame,
                                        const Eigen::Vector3d& point) {
  const Frame& f = model.frames[frame];
  return f.p + f.R * point;
}

template <class S>
Vector3<S> framePointInBody(const Model& model, int frame, const Vector3<S>& point) {
  const Frame& f = model.frames[frame];
  return castV<S>(f.p) + castM<S>(f.R) * point;
}

}  // namespace internal

template <class S>
void forwardKinematics(const Model& model, Data<S>& data, VecIn<S> q) {
  internal::fkPlacements<S>(model, data, q);
}

template <class S>
void forwardKinematics(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v) {
  internal::fkPlacements<S>(model, data, q);
  internal::fkVelocities<S>(model, data, v, nullptr);
}

template <class S>
void forwardKinematics(const Model& model, Data<S>& data, VecIn<S> q, VecIn<S> v, VecIn<S> a) {
  internal::fkPlacements<S>(model, data, q);
  const Eigen::Ref<const VectorX<S>> ar(a);
  internal::fkVelocities<S>(model, data, v, &ar);
}

template <class S>
Pose<S> framePose(const Model& model, const Data<S>& data, int frame) {
  const Frame& f = model.frames[frame];
  Pose<S> P;
  if (f.body < 0) {
    P.R = internal::castM<S>(f.R);
    P.p = internal::castV<S>(f.p);
  } else {
    P.R = data.oR[f.body] * internal::castM<S>(f.R);
    P.p = data.op[f.body] + data.oR[f.body] * internal::castV<S>(f.p);
  }
  return P;
}

template <class S>
Vector3<S> pointPosition(const Model& model, const Data<S>& data, int frame,
                         const Vector3<S>& point) {
  const Vector3<S> pb = internal::framePointInBody<S>(model, frame, point);
  const int b = model.frames[frame].body;
  if (b < 0) return pb;
  return data.op[b] + data.oR[b] * pb;
}

template <class S>
Vector3<S> pointVelocity(const Model& model, const Data<S>& data, int frame,
                         const Vector3<S>& point) {
  const int b = model.frames[frame].body;
  if (b < 0) return Vector3<S>::Zero();
  const Vector3<S> p = pointPosition(model, data, frame, point);
  const Vector6<S>& V = data.ov[b];
  return V.template head<3>() + V.template tail<3>().cross(p);
}

template <class S>
Vector3<S> pointAcceleration(const Model& model, const Data<S>& data, int frame,
                             const Vector3<S>& point) {
  const int b = model.frames[frame].body;
  if (b < 0) return Vector3<S>::Zero();
  const Vector3<S> p = pointPosition(model, data, frame, point);
  const Vector6<S>& V = data.ov[b];
  const Vector6<S>& A = data.oa[b];
  const Vector3<S> w = V.template tail<3>();
  const Vector3<S> vp = V.template head<3>() + w.cross(p);
  return A.template head<3>() + A.template tail<3>().cross(p) + w.cross(vp);
}

template <class S>
Vector6<S> frameVelocity(const Model& model, const Data<S>& data, int frame) {
  const int b = model.frames[frame].body;
  Vector6<S> r = Vector6<S>::Zero();
  if (b < 0) return r;
  const Vector3<S> p = framePose(model, data, frame).p;
  const Vector6<S>& V = data.ov[b];
  r.template head<3>() = V.template head<3>() + V.template tail<3>().cross(p);
  r.template tail<3>() = V.template tail<3>();
  return r;
}

template <class S>
void pointJacobian(const Model& model, const Data<S>& data, int frame, const Vector3<S>& point,
                   Eigen::Ref<Matrix3X<S>> J) {
  assert(J.cols() == model.nv);
  J.setZero();
  int k = model.frames[frame].body;
  if (k < 0) return;
  const Vector3<S> p = pointPosition(model, data, frame, point);
  for (; k >= 0; k = model.bodies[k].parent) {
    const Body& b = model.bodies[k];
    for (int c = b.idx_v; c < b.idx_v + b.nv; ++c) {
      const auto S6 = data.J.col(c);
      J.col(c) = S6.template head<3>() + S6.template tail<3>().cross(p);
    }
  }
}

template <class S>
void frameJacobian(const Model& model, const Data<S>& data, int frame,
                   Eigen::Ref<Matrix6X<S>> J) {
  assert(J.cols() == model.nv);
  J.setZero();
  int k = model.frames[frame].body;
  if (k < 0) return;
  const Vector3<S> p = framePose(model, data, frame).p;
  for (; k >= 0; k = model.bodies[k].parent) {
    const Body& b = model.bodies[k];
    for (int c = b.idx_v; c < b.idx_v + b.nv; ++c) {
      const auto S6 = data.J.col(c);
      J.col(c).template head<3>() = S6.template head<3>() + S6.template tail<3>().cross(p);
      J.col(c).template tail<3>() = S6.template tail<3>();
    }
  }
}

template <class S>
Vector3<S> centerOfMass(const Model& model, Data<S>& data) {
  const int nb = model.nbodies();
  S mtot(0);
  Vector3<S> htot = Vector3<S>::Zero();
  for (int i = 0; i < nb; ++i) {
    const Body& b = model.bodies[i];
    data.mc[i] = S(b.mass);
    data.hc[i] = S(b.mass) * (data.op[i] + data.oR[i] * internal::castV<S>(b.com));
    mtot += data.mc[i];
    htot += data.hc[i];
  }
  for (int i = nb - 1; i >= 0; --i) {
    const int p = model.bodies[i].parent;
    if (p >= 0) {
      data.mc[p] += data.mc[i];
      data.hc[p] += data.hc[i];
    }
  }
  data.com = htot / mtot;
  return data.com;
}

template <class S>
Vector3<S> centerOfMassVelocity(const Model& model, Data<S>& data) {
  const int nb = model.nbodies();
  S mtot(0);
  Vector3<S> l = Vector3<S>::Zero();
  for (int i = 0; i < nb; ++i) {
    const Body& b = model.bodies[i];
    const Vector3<S> h = S(b.mass) * (data.op[i] + data.oR[i] * internal::castV<S>(b.com));
    const Vector6<S>& V = data.ov[i];
    l += S(b.mass) * V.template head<3>() + V.template tail<3>().cross(h);
    mtot += S(b.mass);
  }
  return l / mtot;
}

template <class S>
const Matrix3X<S>& centerOfMassJacobian(const Model& model, Data<S>& data) {
  centerOfMass(model, data);
  S mtot(0);
  for (const Body& b : model.bodies) mtot += S(b.mass);
  const S inv = S(1) / mtot;
  for (int k = 0; k < model.nbodies(); ++k) {
    const Body& b = model.bodies[k];
    for (int c = b.idx_v; c < b.idx_v + b.nv; ++c) {
      const auto S6 = data.J.col(c);
      data.Jcom.col(c) =
          inv * (data.mc[k] * S6.template head<3>() + S6.template tail<3>().cross(data.hc[k]));
    }
  }
  return data.Jcom;
}

template <class S>
Vector3<S> centerOfMassAcceleration(const Model& model, const Data<S>& data) {
  S mtot(0);
  Vector3<S> r = Vector3<S>::Zero();
  for (int i = 0; i < model.nbodies(); ++i) {
    const Body& b = model.bodies[i];
    const S m(b.mass);
    const Vector3<S> h = m * (data.op[i] + data.oR[i] * internal::castV<S>(b.com));
    const Vector6<S>& V = data.ov[i];
    const Vector6<S>& A = data.oa[i];
    const Vector3<S> w = V.template tail<3>();
    r += m * A.template head<3>() + A.template tail<3>().cross(h) +
         w.cross(m * V.template head<3>() + w.cross(h));
    mtot += m;
  }
  return r / mtot;
}

template <class S>
VectorX<S> integrate(const Model& model, VecIn<S> q, VecIn<S> v, const S& dt) {
  VectorX<S> out(model.nq);
  if (model.base == BaseType::kFloating) {
    const Eigen::Matrix<S, 4, 1> quat = q.template segment<4>(3);
    const Matrix3<S> R = internal::quatToRotation<S>(quat(0), quat(1), quat(2), quat(3));
    out.template head<3>() = q.template head<3>() + R * (v.template head<3>() * dt);
    const Vector3<S> w = v.template segment<3>(3) * dt;
    out.template segment<4>(3) = internal::quatMul<S>(quat, internal::quatExp<S>(w));
    out.tail(model.nq - 7) = q.tail(model.nq - 7) + v.tail(model.nv - 6) * dt;
  } else {
    out = q + v * dt;
  }
  return out;
}

template <class S>
VectorX<S> difference(const Model& model, VecIn<S> q0, VecIn<S> q1) {
  VectorX<S> out(model.nv);
  if (model.base == BaseType::kFloating) {
    Eigen::Matrix<S, 4, 1> a = q0.template segment<4>(3);
    const Eigen::Matrix<S, 4, 1> b = q1.template segment<4>(3);
    const Matrix3<S> R = internal::quatToRotation<S>(a(0), a(1), a(2), a(3));
    out.template head<3>() = R.transpose() * (q1.template head<3>() - q0.template head<3>());
    Eigen::Matrix<S, 4, 1> ainv;
    ainv << -a(0), -a(1), -a(2), a(3);
    out.template segment<3>(3) = internal::quatLog<S>(internal::quatMul<S>(ainv, b));
    out.tail(model.nv - 6) = q1.tail(model.nq - 7) - q0.tail(model.nq - 7);
  } else {
    out = q1 - q0;
  }
  return out;
}

template <class S>
MatrixX<S> configurationRateMatrix(const Model& model, VecIn<S> q) {
  MatrixX<S> N = MatrixX<S>::Zero(model.nq, model.nv);
  if (model.base == BaseType::kFloating) {
    const S x = q(3), y = q(4), z = q(5), w = q(6);
    N.template block<3, 3>(0, 0) = internal::quatToRotation<S>(x, y, z, w);
    // d/dt (x, y, z, w) = ½ quat ⊗ (ω, 0)
    Eigen::Matrix<S, 4, 3> G;
    G << w, -z, y,  //
        z, w, -x,   //
        -y, x, w,   //
        -x, -y, -z;
    N.template block<4, 3>(3, 3) = S(0.5) * G;
    for (int i = 0; i < model.nv - 6; ++i) N(7 + i, 6 + i) = S(1);
  } else {
    for (int i = 0; i < model.nv; ++i) N(i, i) = S(1);
  }
  return N;
}

template <class S>
VectorX<S> configurationRate(const Model& model, VecIn<S> q, VecIn<S> v) {
  if (model.base != BaseType::kFloating) return VectorX<S>(v);
  VectorX<S> qd(model.nq);
  const Eigen::Matrix<S, 4, 1> quat = q.template segment<4>(3);
  qd.template head<3>() =
      internal::quatToRotation<S>(quat(0), quat(1), quat(2), quat(3)) * v.template head<3>();
  Eigen::Matrix<S, 4, 1> wq;
  wq << v(3), v(4), v(5), S(0);
  qd.template segment<4>(3) = S(0.5) * internal::quatMul<S>(quat, wq);
  qd.tail(model.nq - 7) = v.tail(model.nv - 6);
  return qd;
}

template <class S>
void normalize(const Model& model, Eigen::Ref<VectorX<S>> q) {
  if (model.base != BaseType::kFloating) return;
  using std::sqrt;
  const S n = sqrt(q.template segment<4>(3).squaredNorm());
  q.template segment<4>(3) /= n;
}

template <class S>
S kineticEnergy(const Model& model, Data<S>& data, VecIn<S> v) {
  S T(0);
  for (int i = 0; i < model.nbodies(); ++i) {
    const Body& b = model.bodies[i];
    const S m(b.mass);
    const Vector3<S> c = data.op[i] + data.oR[i] * internal::castV<S>(b.com);
    const Matrix3<S> Rc = data.oR[i] * internal::castM<S>(b.inertia_com) *
                          data.oR[i].transpose();
    // Inertia about the world origin: Rc + m (c·c I − c cᵀ)
    const Matrix3<S> I = Rc + m * (c.squaredNorm() * Matrix3<S>::Identity() - c * c.transpose());
    const Vector6<S> h = internal::applyInertia<S>(m, m * c, I, data.ov[i]);
    T += S(0.5) * data.ov[i].dot(h);
  }
  for (int k = 0; k < model.nv; ++k) T += S(0.5) * S(model.v_armature[k]) * v(k) * v(k);
  return T;
}

template <class S>
S potentialEnergy(const Model& model, Data<S>& data) {
  S U(0);
  for (int i = 0; i < model.nbodies(); ++i) {
    const Body& b = model.bodies[i];
    const Vector3<S> c = data.op[i] + data.oR[i] * internal::castV<S>(b.com);
    U -= S(b.mass) * internal::castV<S>(model.gravity).dot(c);
  }
  return U;
}

}  // namespace romopt::multibody
