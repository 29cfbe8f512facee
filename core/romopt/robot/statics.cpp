#include "romopt/robot/statics.h"

#include <Eigen/QR>
#include <cmath>

#include "romopt/multibody/constraints.h"
#include "romopt/multibody/dynamics.h"
#include "romopt/robot/robot.h"

namespace romopt::robot {

StaticTorques static_torques(const Robot& robot, const Eigen::VectorXd& q, const std::vector<int>& feet) {
  namespace mb = romopt::multibody;
  const auto& model = robot.model();
  const auto& spec = robot.spec();
  const mb::ConstraintSet set = robot.contact_constraints(feet, true, q);
  mb::Data<double> data(model);
  mb::ConstraintData<double> cdata(model, set);
  mb::computeConstraints<double>(model, data, set, cdata, q);
  const Eigen::VectorXd g = mb::gravity<double>(model, data, q);
  const int nu = spec.nu, m = cdata.m;
  // minimize ‖W x‖ subject to A x = g, x = [u; λ]: x = W⁻¹ (A W⁻¹)⁺ g
  Eigen::MatrixXd A(model.nv, nu + m);
  A << spec.B, cdata.J.transpose();
  const double weight_scale = model.totalMass() * 9.80665;
  Eigen::VectorXd w(nu + m);
  w.head(nu).setOnes();
  w.tail(m).setConstant(1e-3 / weight_scale);
  const Eigen::MatrixXd Aw = A * w.cwiseInverse().asDiagonal();
  const Eigen::VectorXd y = Aw.completeOrthogonalDecomposition().solve(g);
  const Eigen::VectorXd x = w.cwiseInverse().asDiagonal() * y;
  StaticTorques s;
  s.u = x.head(nu);
  s.lambda = x.tail(m);
  s.residual = (A * x - g).lpNorm<Eigen::Infinity>();
  s.max_limit_ratio = 0;
  for (int i = 0; i < nu; ++i) s.max_limit_ratio = std::max(s.max_limit_ratio, std::abs(s.u[i]) / spec.torque_limit[i]);
  s.within_limits = s.residual < 1e-6 && s.max_limit_ratio <= 1.0;
  // vertical rows of the contacts
  s.min_normal_force = std::numeric_limits<double>::infinity();
  int row = 0;
  for (const auto& c : set.contacts) {
    for (int k = 0; k < 3; ++k) {
      if (!c.axes[k]) continue;
      if (k == 2) s.min_normal_force = std::min(s.min_normal_force, s.lambda[row]);
      ++row;
    }
  }
  return s;
}

}  // namespace romopt::robot
