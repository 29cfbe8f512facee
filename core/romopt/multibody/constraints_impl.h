#pragma once
// Implementation of constraints.h (included by it).
#include <cmath>

namespace romopt::multibody {

template <class S>
ConstraintData<S>::ConstraintData(const Model& model, const ConstraintSet& set)
    : ldlt(set.dim()) {
  m = set.dim();
  const int nv = model.nv;
  phi = VectorX<S>::Zero(m);
  J = MatrixX<S>::Zero(m, nv);
  Jdotv = VectorX<S>::Zero(m);
  lambda = VectorX<S>::Zero(m);
  ddq = VectorX<S>::Zero(nv);
  MinvJt = MatrixX<S>::Zero(nv, m);
  A = MatrixX<S>::Zero(m, m);
  rhs = VectorX<S>::Zero(m);
  tmp = VectorX<S>::Zero(m);
  Jp = Matrix3X<S>::Zero(3, nv);
  Jq = Matrix3X<S>::Zero(3, nv);
}

namespace internal {

/// Constraint rows from data after forward kinematics: any of φ, J, J v (needs v in data),
/// acc = J a + J̇ v (needs data.oa; with FK(q, v) that is J̇ v). Null pointers are skipped.
template <class S>
void constraintRows(const Model& model, const Data<S>& data, const ConstraintSet& set,
                    VectorX<S>* phi, MatrixX<S>* J, VectorX<S>* vel, VectorX<S>* acc,
                    Matrix3X<S>& Jp, Matrix3X<S>& Jq) {
  using std::sqrt;
  int row = 0;
  for (const PointContact& c : set.contacts) {
    const Vector3<S> pt = castV<S>(c.point);
    Vector3<S> p, vp, ap;
    if (phi) p = pointPosition<S>(model, data, c.frame, pt);
    if (vel) vp = pointVelocity<S>(model, data, c.frame, pt);
    if (acc) ap = pointAcceleration<S>(model, data, c.frame, pt);
    if (J) pointJacobian<S>(model, data, c.frame, pt, Jp);
    for (int k = 0; k < 3; ++k) {
      if (!c.axes[k]) continue;
      if (phi) (*phi)(row) = p(k) - S(c.anchor(k));
      if (vel) (*vel)(row) = vp(k);
      if (acc) (*acc)(row) = ap(k);
      if (J) J->row(row) = Jp.row(k);
      ++row;
    }
  }
  for (const DistanceConstraint& d : set.distances) {
    const Vector3<S> pa = castV<S>(d.point_a), pb = castV<S>(d.point_b);
    const Vector3<S> r = pointPosition<S>(model, data, d.frame_a, pa) -
                         pointPosition<S>(model, data, d.frame_b, pb);
    const S n = sqrt(r.squaredNorm());
    const Vector3<S> e = r / n;
    if (phi) (*phi)(row) = n - S(d.distance);
    if (vel || acc) {
      const Vector3<S> rd = pointVelocity<S>(model, data, d.frame_a, pa) -
                            pointVelocity<S>(model, data, d.frame_b, pb);
      const S erd = e.dot(rd);
      if (vel) (*vel)(row) = erd;
      if (acc) {
        const Vector3<S> rdd = pointAcceleration<S>(model, data, d.frame_a, pa) -
                               pointAcceleration<S>(model, data, d.frame_b, pb);
        (*acc)(row) = e.dot(rdd) + (rd.squaredNorm() - erd * erd) / n;
      }
    }
    if (J) {
      pointJacobian<S>(model, data, d.frame_a, pa, Jp);
      pointJacobian<S>(model, data, d.frame_b, pb, Jq);
      J->row(row).noalias() = e.transpose() * (Jp - Jq);
    }
    ++row;
  }
}

/// λ = A⁺ b for symmetric PSD A factored by the pivoted LDLT, zero pivots (relative `tol`)
/// dropped. Returns the number of pivots kept.
template <class S>
int ldltSolveThresholded(const Eigen::LDLT<MatrixX<S>>& ldlt, VectorX<S>& x, double tol) {
  using std::abs;
  const int m = static_cast<int>(x.size());
  if (m == 0) return 0;
  x = ldlt.transpositionsP() * x;
  ldlt.matrixL().solveInPlace(x);
  const auto D = ldlt.vectorD();
  S dmax(0);
  for (int i = 0; i < m; ++i)
    if (abs(D(i)) > dmax) dmax = abs(D(i));
  int rank = 0;
  for (int i = 0; i < m; ++i) {
    if (abs(D(i)) > S(tol) * dmax) {
      x(i) /= D(i);
      ++rank;
    } else {
      x(i) = S(0);
    }
  }
  ldlt.matrixU().solveInPlace(x);
  x = ldlt.transpositionsP().transpose() * x;
  return rank;
}

}  // namespace internal

template <class S>
void computeConstraints(const Model& model, Data<S>& data, const ConstraintSet& set,
                        ConstraintData<S>& cdata, VecIn<S> q) {
  internal::fkPlacements<S>(model, data, q);
  internal::constraintRows<S>(model, data, set, &cdata.phi, &cdata.J, nullptr, nullptr, cdata.Jp,
                              cdata.Jq);
}

template <class S>
void computeConstraints(const Model& model, Data<S>& data, const ConstraintSet& set,
                        ConstraintData<S>& cdata, VecIn<S> q, VecIn<S> v) {
  internal::fkPlacements<S>(model, data, q);
  internal::fkVelocities<S>(model, data, v, nullptr);
  internal::constraintRows<S>(model, data, set, &cdata.phi, &cdata.J, nullptr, &cdata.Jdotv,
                              cdata.Jp, cdata.Jq);
}

template <class S>
void constrainedForwardDynamics(const Model& model, Data<S>& data, const ConstraintSet& set,
                                ConstraintData<S>& cdata, VecIn<S> q, VecIn<S> v, VecIn<S> tau) {
  forwardDynamics<S>(model, data, q, v, tau);  // unconstrained v̇ (and M, its LLT, h, FK)
  internal::constraintRows<S>(model, data, set, &cdata.phi, &cdata.J, nullptr, &cdata.Jdotv,
                              cdata.Jp, cdata.Jq);
  if (cdata.m == 0) {
    cdata.ddq = data.ddq;
    cdata.rank = 0;
    return;
  }
  cdata.MinvJt = cdata.J.transpose();
  data.llt.solveInPlace(cdata.MinvJt);
  cdata.A.noalias() = cdata.J * cdata.MinvJt;
  cdata.ldlt.compute(cdata.A);
  // A λ = −J̇v − J v̇_free
  cdata.rhs = -cdata.Jdotv;
  cdata.rhs.noalias() -= cdata.J * data.ddq;
  cdata.lambda = cdata.rhs;
  cdata.rank = internal::ldltSolveThresholded<S>(cdata.ldlt, cdata.lambda, 1e-11);
  cdata.ddq = data.ddq;
  cdata.ddq.noalias() += cdata.MinvJt * cdata.lambda;
}

}  // namespace romopt::multibody
