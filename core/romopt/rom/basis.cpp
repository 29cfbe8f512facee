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

}  // namespace romopt::rom
