#include "romopt/trajopt/configuration_map.h"

#include "romopt/multibody/spatial.h"

namespace romopt::trajopt {

namespace {

using Mat43 = Eigen::Matrix<double, 4, 3>;

/// quat ⊗ (ω, 0) = G(quat) ω, quaternion as (x, y, z, w).
Mat43 G(const Eigen::Vector4d& q) {
  const double x = q(0), y = q(1), z = q(2), w = q(3);
  Mat43 g;
  g << w, -z, y,  //
      z, w, -x,   //
      -y, x, w,   //
      -x, -y, -z;
  return g;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

Eigen::Matrix3d rotation(const Eigen::Vector4d& qhat) {
  return multibody::internal::quatToRotation<double>(qhat(0), qhat(1), qhat(2), qhat(3));
}

}  // namespace

ConfigurationMap::ConfigurationMap(const multibody::Model& model)
    : nq_(model.nq), nv_(model.nv), floating_(model.base == multibody::BaseType::kFloating) {}

Eigen::VectorXd ConfigurationMap::normalized(const Eigen::VectorXd& q) const {
  Eigen::VectorXd out = q;
  if (floating_) out.segment<4>(3).normalize();
  return out;
}

void ConfigurationMap::tangent_map(const Eigen::VectorXd& q, Eigen::MatrixXd& T) const {
  T.setZero(nv_, nq_);
  if (!floating_) {
    T.setIdentity();
    return;
  }
  const Eigen::Vector4d quat = q.segment<4>(3);
  const double n = quat.norm();
  const Eigen::Vector4d qhat = quat / n;
  T.block<3, 3>(0, 0) = rotation(qhat).transpose();
  T.block<3, 4>(3, 3) = 2.0 / n * G(qhat).transpose();
  for (int i = 6; i < nv_; ++i) T(i, i + 1) = 1.0;
}

void ConfigurationMap::apply_tangent_map(const Eigen::VectorXd& q, const Eigen::MatrixXd& D,
                                         Eigen::Ref<Eigen::MatrixXd> out) const {
  if (!floating_) {
    out = D;
    return;
  }
  const Eigen::Vector4d quat = q.segment<4>(3);
  const double n = quat.norm();
  const Eigen::Vector4d qhat = quat / n;
  const Eigen::Matrix3d Rt = rotation(qhat).transpose();
  const Eigen::Matrix<double, 3, 4> Gt = 2.0 / n * G(qhat).transpose();
  out.leftCols<3>().noalias() = D.leftCols<3>() * Rt;
  out.middleCols<4>(3).noalias() = D.middleCols<3>(3) * Gt;
  out.rightCols(nq_ - 7) = D.rightCols(nv_ - 6);
}

void ConfigurationMap::rate(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& qdot,
                            Eigen::MatrixXd* dq, Eigen::MatrixXd* dv) const {
  if (!floating_) {
    qdot = v;
    if (dq) dq->setZero(nq_, nq_);
    if (dv) dv->setIdentity(nq_, nv_);
    return;
  }
  const Eigen::Vector4d quat = q.segment<4>(3);
  const double n = quat.norm();
  const Eigen::Vector4d qhat = quat / n;
  const Eigen::Matrix3d R = rotation(qhat);
  const Eigen::Vector3d vl = v.head<3>(), w = v.segment<3>(3);
  const Mat43 Gq = G(quat);
  qdot.resize(nq_);
  qdot.head<3>() = R * vl;
  qdot.segment<4>(3) = 0.5 * Gq * w;
  qdot.tail(nq_ - 7) = v.tail(nv_ - 6);
  if (dq) {
    dq->setZero(nq_, nq_);
    // ∂(R v_lin)/∂quat = −R [v_lin]× · 2 G(q̂)ᵀ / n
    dq->block<3, 4>(0, 3) = -R * skew(vl) * (2.0 / n) * G(qhat).transpose();
    Eigen::Matrix4d D;  // ∂(G(q) ω)/∂q
    D << 0, w.z(), -w.y(), w.x(),  //
        -w.z(), 0, w.x(), w.y(),   //
        w.y(), -w.x(), 0, w.z(),   //
        -w.x(), -w.y(), -w.z(), 0;
    dq->block<4, 4>(3, 3) = 0.5 * D;
  }
  if (dv) {
    dv->setZero(nq_, nv_);
    dv->block<3, 3>(0, 0) = R;
    dv->block<4, 3>(3, 3) = 0.5 * Gq;
    for (int i = 6; i < nv_; ++i) (*dv)(i + 1, i) = 1.0;
  }
}

void ConfigurationMap::velocity_from_rate(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                          Eigen::VectorXd& v, Eigen::MatrixXd* dq,
                                          Eigen::MatrixXd* dqdot) const {
  if (!floating_) {
    v = qdot;
    if (dq) dq->setZero(nv_, nq_);
    if (dqdot) dqdot->setIdentity(nv_, nq_);
    return;
  }
  const Eigen::Vector4d quat = q.segment<4>(3);
  const double n2 = quat.squaredNorm(), n = std::sqrt(n2);
  const Eigen::Vector4d qhat = quat / n;
  const Eigen::Matrix3d R = rotation(qhat);
  const Eigen::Vector3d pd = qdot.head<3>();
  const Eigen::Vector4d a = qdot.segment<4>(3);
  const Mat43 Gq = G(quat);
  v.resize(nv_);
  const Eigen::Vector3d vl = R.transpose() * pd;
  const Eigen::Vector3d Gta = Gq.transpose() * a;
  v.head<3>() = vl;
  v.segment<3>(3) = 2.0 / n2 * Gta;
  v.tail(nv_ - 6) = qdot.tail(nq_ - 7);
  if (dq) {
    dq->setZero(nv_, nq_);
    dq->block<3, 4>(0, 3) = skew(vl) * (2.0 / n) * G(qhat).transpose();
    Eigen::Matrix<double, 3, 4> D;  // ∂(G(q)ᵀ a)/∂q
    D << -a(3), -a(2), a(1), a(0),  //
        a(2), -a(3), -a(0), a(1),   //
        -a(1), a(0), -a(3), a(2);
    dq->block<3, 4>(3, 3) = 2.0 / n2 * D - (4.0 / (n2 * n2)) * Gta * quat.transpose();
  }
  if (dqdot) {
    dqdot->setZero(nv_, nq_);
    dqdot->block<3, 3>(0, 0) = R.transpose();
    dqdot->block<3, 4>(3, 3) = 2.0 / n2 * Gq.transpose();
    for (int i = 6; i < nv_; ++i) (*dqdot)(i, i + 1) = 1.0;
  }
}

}  // namespace romopt::trajopt
