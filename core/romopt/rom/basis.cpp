#include "romopt/rom/basis.h"

#include "romopt/common/error.h"

namespace romopt::rom {

void Basis::motion(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                   const Eigen::Ref<const Eigen::VectorXd>&, BasisMotion&) const {
  const std::string type = description().value("type", std::string("?"));
  throw InputError("basis '" + type +
                   "' cannot be used as an embedding in trajectory optimization because it does not provide "
                   "motion derivatives (Basis::motion: the derivatives of phidot and phiddot); use a basis that "
                   "does (monomial, trigonometric, lip_dynamics, composite, mirrored) or implement motion()");
}

void Basis::motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                          const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                          BasisMotion& out) const {
  thread_local BasisMotion all;
  motion(x, xdot, xddot, all);
  const int n = static_cast<int>(features.size());
  out.resize(n, input_size());
  for (int r = 0; r < n; ++r) {
    const int k = features[r];
    out.phi[r] = all.phi[k];
    out.phidot[r] = all.phidot[k];
    out.phiddot[r] = all.phiddot[k];
    out.J.row(r) = all.J.row(k);
    out.dphidot_dx.row(r) = all.dphidot_dx.row(k);
    out.dphiddot_dx.row(r) = all.dphiddot_dx.row(k);
    out.dphiddot_dxdot.row(r) = all.dphiddot_dxdot.row(k);
  }
}

}  // namespace romopt::rom
