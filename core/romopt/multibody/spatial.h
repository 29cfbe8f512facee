#pragma once
// Fixed-size spatial algebra on [linear; angular] 6-vectors, generic in the scalar (double,
// Eigen::AutoDiffScalar, ceres::Jet). Internal helpers of the multibody algorithms.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "romopt/multibody/data.h"

namespace romopt::multibody::internal {

template <class S>
inline Vector3<S> lin(const Vector6<S>& m) { return m.template head<3>(); }
template <class S>
inline Vector3<S> ang(const Vector6<S>& m) { return m.template tail<3>(); }

/// Motion cross product m1 × m2.
template <class S>
inline Vector6<S> crossMotion(const Vector6<S>& a, const Vector6<S>& b) {
  const Vector3<S> av = a.template head<3>(), aw = a.template tail<3>();
  const Vector3<S> bv = b.template head<3>(), bw = b.template tail<3>();
  Vector6<S> r;
  r.template head<3>() = aw.cross(bv) + av.cross(bw);
  r.template tail<3>() = aw.cross(bw);
  return r;
}

/// Force cross product m ×* f.
template <class S>
inline Vector6<S> crossForce(const Vector6<S>& m, const Vector6<S>& f) {
  const Vector3<S> mv = m.template head<3>(), mw = m.template tail<3>();
  const Vector3<S> fl = f.template head<3>(), fa = f.template tail<3>();
  Vector6<S> r;
  r.template head<3>() = mw.cross(fl);
  r.template tail<3>() = mw.cross(fa) + mv.cross(fl);
  return r;
}

/// Rigid-body inertia about the world origin: mass m, first moment h = m c, rotational
/// inertia I about the origin. Y · (v, ω) = (m v − h × ω, h × v + I ω).
template <class S>
inline Vector6<S> applyInertia(const S& m, const Vector3<S>& h, const Matrix3<S>& I,
                               const Vector6<S>& x) {
  const Vector3<S> v = x.template head<3>(), w = x.template tail<3>();
  Vector6<S> r;
  r.template head<3>() = m * v - h.cross(w);
  r.template tail<3>() = h.cross(v) + I * w;
  return r;
}

template <class S>
inline Matrix3<S> skew(const Vector3<S>& a) {
  Matrix3<S> r;
  r << S(0), -a(2), a(1), a(2), S(0), -a(0), -a(1), a(0), S(0);
  return r;
}

/// Rotation of angle `q` about the unit axis `a` (Rodrigues).
template <class S>
inline Matrix3<S> axisRotation(const Eigen::Vector3d& a, const S& q) {
  using std::cos;
  using std::sin;
  const S c = cos(q), s = sin(q);
  const S t = S(1) - c;
  Matrix3<S> R;
  R(0, 0) = c + t * a(0) * a(0);
  R(1, 1) = c + t * a(1) * a(1);
  R(2, 2) = c + t * a(2) * a(2);
  R(0, 1) = t * a(0) * a(1) - s * a(2);
  R(1, 0) = t * a(0) * a(1) + s * a(2);
  R(0, 2) = t * a(0) * a(2) + s * a(1);
  R(2, 0) = t * a(0) * a(2) - s * a(1);
  R(1, 2) = t * a(1) * a(2) - s * a(0);
  R(2, 1) = t * a(1) * a(2) + s * a(0);
  return R;
}

/// Rotation matrix of the quaternion (x, y, z, w) (assumed unit; no normalization, so that
/// first-order tangent seeds q ⊗ (δ/2, 1) give exact first derivatives).
template <class S>
inline Matrix3<S> quatToRotation(const S& x, const S& y, const S& z, const S& w) {
  Matrix3<S> R;
  const S xx = x * x, yy = y * y, zz = z * z;
  const S xy = x * y, xz = x * z, yz = y * z, wx = w * x, wy = w * y, wz = w * z;
  R(0, 0) = S(1) - S(2) * (yy + zz);
  R(0, 1) = S(2) * (xy - wz);
  R(0, 2) = S(2) * (xz + wy);
  R(1, 0) = S(2) * (xy + wz);
  R(1, 1) = S(1) - S(2) * (xx + zz);
  R(1, 2) = S(2) * (yz - wx);
  R(2, 0) = S(2) * (xz - wy);
  R(2, 1) = S(2) * (yz + wx);
  R(2, 2) = S(1) - S(2) * (xx + yy);
  return R;
}

/// Quaternion product a ⊗ b, both stored (x, y, z, w).
template <class S>
inline Eigen::Matrix<S, 4, 1> quatMul(const Eigen::Matrix<S, 4, 1>& a,
                                      const Eigen::Matrix<S, 4, 1>& b) {
  const Vector3<S> av = a.template head<3>(), bv = b.template head<3>();
  Eigen::Matrix<S, 4, 1> r;
  r.template head<3>() = a(3) * bv + b(3) * av + av.cross(bv);
  r(3) = a(3) * b(3) - av.dot(bv);
  return r;
}

/// Unit quaternion exp(ω/2) for a rotation vector ω (series near 0, AD-safe).
template <class S>
inline Eigen::Matrix<S, 4, 1> quatExp(const Vector3<S>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S t2 = w.squaredNorm();
  S c, k;  // cos(θ/2), sin(θ/2)/θ
  if (t2 < S(1e-12)) {
    c = S(1) - t2 / S(8);
    k = S(0.5) - t2 / S(48);
  } else {
    const S t = sqrt(t2);
    c = cos(t / S(2));
    k = sin(t / S(2)) / t;
  }
  Eigen::Matrix<S, 4, 1> r;
  r.template head<3>() = k * w;
  r(3) = c;
  return r;
}

/// Rotation vector of a unit quaternion (shortest rotation: sign of w chosen ≥ 0).
template <class S>
inline Vector3<S> quatLog(Eigen::Matrix<S, 4, 1> q) {
  using std::atan2;
  using std::sqrt;
  if (q(3) < S(0)) q = -q;
  const Vector3<S> v = q.template head<3>();
  const S s2 = v.squaredNorm();
  if (s2 < S(1e-14)) {
    // θ ≈ 2 s / w, to second order
    return (S(2) / q(3) - S(2) * s2 / (S(3) * q(3) * q(3) * q(3))) * v;
  }
  const S s = sqrt(s2);
  const S theta = S(2) * atan2(s, q(3));
  return (theta / s) * v;
}

}  // namespace romopt::multibody::internal
