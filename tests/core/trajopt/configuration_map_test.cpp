// ConfigurationMap: rate, velocity_from_rate and the tangent map against central differences
// (apply_tangent_map against the product with tangent_map).
#include <gtest/gtest.h>

#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/trajopt/configuration_map.h"
#include "../multibody/test_util.h"

namespace {

using romopt::trajopt::ConfigurationMap;
namespace mb = romopt::multibody;

std::shared_ptr<romopt::robot::Robot> cassie() {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie");
}

Eigen::MatrixXd fd(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x) {
  return romopt::multibody::test::fdVector(x, f);
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(1.0, b.norm()); }

TEST(ConfigurationMap, RateAndInverseMatchFiniteDifferences) {
  auto robot = cassie();
  const auto& model = robot->model();
  ConfigurationMap cm(model);
  for (unsigned seed = 1; seed < 4; ++seed) {
    Eigen::VectorXd q = mb::randomConfiguration(model, seed);
    q.segment<4>(3) *= 1.1;  // off the unit sphere: the maps must still be exact
    Eigen::VectorXd v = Eigen::VectorXd::Random(model.nv);
    Eigen::VectorXd qd, vv;
    Eigen::MatrixXd dq, dv, dq2, dqd;
    cm.rate(q, v, qd, &dq, &dv);
    EXPECT_LT(rel(dq, fd([&](const Eigen::VectorXd& a) { Eigen::VectorXd r; cm.rate(a, v, r); return r; }, q)), 1e-7);
    EXPECT_LT(rel(dv, fd([&](const Eigen::VectorXd& a) { Eigen::VectorXd r; cm.rate(q, a, r); return r; }, v)), 1e-7);
    // velocity_from_rate is the left inverse of rate
    cm.velocity_from_rate(q, qd, vv, &dq2, &dqd);
    EXPECT_LT((vv - v).norm(), 1e-12);
    EXPECT_LT(rel(dq2, fd([&](const Eigen::VectorXd& a) { Eigen::VectorXd r; cm.velocity_from_rate(a, qd, r); return r; }, q)), 1e-7);
    EXPECT_LT(rel(dqd, fd([&](const Eigen::VectorXd& a) { Eigen::VectorXd r; cm.velocity_from_rate(q, a, r); return r; }, qd)), 1e-7);
  }
}

TEST(ConfigurationMap, TangentMapChainsModelJacobians) {
  auto robot = cassie();
  const auto& model = robot->model();
  ConfigurationMap cm(model);
  const int toe = model.frameId("toe_left");
  const Eigen::Vector3d pt(0.03, 0.05, 0.0);
  mb::Data<double> d(model);
  auto pos = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    mb::forwardKinematics<double>(model, d, cm.normalized(q));
    return mb::pointPosition<double>(model, d, toe, pt);
  };
  for (unsigned seed = 1; seed < 4; ++seed) {
    Eigen::VectorXd q = mb::randomConfiguration(model, seed);
    q.segment<4>(3) *= 0.9;
    mb::forwardKinematics<double>(model, d, cm.normalized(q));
    Eigen::Matrix3Xd Jt(3, model.nv);
    mb::pointJacobian<double>(model, d, toe, pt, Jt);
    Eigen::MatrixXd T;
    cm.tangent_map(q, T);
    EXPECT_LT(rel(Jt * T, fd(pos, q)), 1e-7) << "seed " << seed;
    // apply_tangent_map is the product with T, by blocks
    const Eigen::MatrixXd D = Eigen::MatrixXd::Random(5, model.nv);
    Eigen::MatrixXd DT(5, model.nq);
    cm.apply_tangent_map(q, D, DT);
    EXPECT_LT((DT - D * T).norm(), 1e-13 * (D * T).norm()) << "seed " << seed;
  }
}

}  // namespace
