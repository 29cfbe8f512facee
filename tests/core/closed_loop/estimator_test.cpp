// The base state estimator (romopt/closed_loop/estimator.h) on Cassie: the JSON's errors; in the
// air it integrates the accelerometer (free fall: v = −g t, p = p0 − g t²/2); standing with both
// feet down, leg odometry holds the base still whatever the base velocity read says and the
// accelerometer is biased; and a base moving over planted feet (its joints' rates consistent with
// it) is estimated at that velocity.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "romopt/closed_loop/estimator.h"
#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"

using romopt::InputError;
using romopt::closed_loop::BaseEstimator;
using romopt::closed_loop::EstimatorOptions;
using romopt::terrain::Terrain;
using nlohmann::json;

namespace {

std::shared_ptr<romopt::robot::Robot> cassie() {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie");
}

EstimatorOptions on() {
  EstimatorOptions o;
  o.enabled = true;
  return o;
}

}  // namespace

TEST(Estimator, BadSettingsAreRefusedAtTheirPointer) {
  auto error = [](const json& j) {
    try {
      (void)EstimatorOptions::from_json(j, "exp.json:/settings/proxy/estimator");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(json::array()).find("/proxy/estimator: must be an object"), std::string::npos);
  EXPECT_NE(error({{"gain", 1}}).find("/estimator/gain: unknown key"), std::string::npos);
  EXPECT_NE(error({{"process_noise", 0}}).find("/estimator/process_noise: must be in (0, 100]"), std::string::npos);
  EXPECT_EQ(error(json::object()), "");
  EXPECT_TRUE(EstimatorOptions::from_json(json::object(), "").enabled);
  EXPECT_FALSE(EstimatorOptions::from_json(nullptr, "").enabled);
}

TEST(Estimator, InTheAirItIntegratesTheAccelerometer) {
  auto r = cassie();
  const Terrain ground = Terrain::flat();
  BaseEstimator est(*r, ground, on());
  Eigen::VectorXd q = r->standing_pose();
  q[2] += 1.0;
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(r->nv());
  est.reset(q, v);
  const std::vector<bool> none(r->spec().contact_points().size(), false);
  Eigen::VectorXd qe, ve;
  const double dt = 1e-3;
  for (int k = 0; k <= 200; ++k) est.update(k * dt, q, v, Eigen::Vector3d::Zero(), none, qe, ve);  // f = 0: falling
  const double t = 0.2;
  EXPECT_NEAR(ve[2], -9.81 * t, 1e-9);  // upright: base frame = world
  EXPECT_NEAR(qe[2], q[2] - 0.5 * 9.81 * t * t, 1e-9);
  EXPECT_NEAR(ve[0], 0.0, 1e-12);
  // the joints, the attitude and the angular rate are the reads
  EXPECT_EQ(qe.tail(r->nq() - 3), q.tail(r->nq() - 3));
  EXPECT_EQ(ve.tail(r->nv() - 3), v.tail(r->nv() - 3));
  EXPECT_THROW(est.update(0.3, q, v, Eigen::Vector3d::Zero(), {true}, qe, ve), InputError);
}

TEST(Estimator, StandingFeetHoldTheBaseWhateverTheReadsSay) {
  auto r = cassie();
  const Terrain ground = Terrain::flat();
  BaseEstimator est(*r, ground, on());
  const Eigen::VectorXd q = r->standing_pose();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(r->nv());
  est.reset(q, v);
  const std::vector<bool> all(r->spec().contact_points().size(), true);
  v.head<3>() << 0.7, -0.4, 0.2;  // a base velocity read the estimator must ignore
  const Eigen::Vector3d biased(0.3, -0.2, 9.81 + 0.5);  // an accelerometer 0.3–0.5 m/s² off
  Eigen::VectorXd qe, ve;
  for (int k = 0; k <= 2000; ++k) est.update(k * 1e-3, q, v, biased, all, qe, ve);
  EXPECT_LT(ve.head<3>().norm(), 0.02) << ve.head<3>().transpose();
  EXPECT_LT((qe.head<3>() - q.head<3>()).norm(), 2e-3) << (qe.head<3>() - q.head<3>()).transpose();
}

TEST(Estimator, ABaseMovingOverPlantedFeetIsEstimatedAtItsVelocity) {
  // the pelvis moves at u over feet held still: the joints' rates follow from the stance
  // constraint, v_joints = −J_joints⁺ (J_base u); the reads carry no base velocity at all
  auto r = cassie();
  const auto& model = r->model();
  const auto points = r->spec().contact_points();
  const Terrain ground = Terrain::flat();
  // the pose is held (q does not move with the base): leave the anchors' position out of it
  EstimatorOptions o = on();
  o.kinematic_position_noise = 1.0;
  BaseEstimator est(*r, ground, o);
  const Eigen::VectorXd q = r->standing_pose();
  const Eigen::Vector3d u(0.3, 0.1, -0.05);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(r->nv());
  v.head<3>() = u;  // base frame = world (upright)
  romopt::multibody::Data<double> d(model);
  romopt::multibody::forwardKinematics<double>(model, d, q);
  Eigen::MatrixXd J(3 * points.size(), model.nv);
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Matrix3Xd Ji(3, model.nv);
    romopt::multibody::pointJacobian<double>(model, d, model.frameId(points[i].frame), points[i].point, Ji);
    J.middleRows(3 * i, 3) = Ji;
  }
  const Eigen::MatrixXd Jj = J.rightCols(model.nv - 6);
  v.tail(model.nv - 6) = -Jj.completeOrthogonalDecomposition().solve(J.leftCols(3) * u);
  ASSERT_LT((J * v).norm(), 1e-9);  // the feet stay: a consistent motion
  est.reset(q, Eigen::VectorXd::Zero(r->nv()));  // starts believing the base still
  Eigen::VectorXd v_read = v;
  v_read.head<3>().setZero();
  const std::vector<bool> all(points.size(), true);
  Eigen::VectorXd qe, ve;
  for (int k = 0; k <= 200; ++k) est.update(k * 1e-3, q, v_read, Eigen::Vector3d(0, 0, 9.81), all, qe, ve);
  EXPECT_LT((ve.head<3>() - u).norm(), 5e-3) << ve.head<3>().transpose();
}
