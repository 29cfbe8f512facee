// The OSC outputs' Jacobians and J̇v against finite differences along a trajectory
// q(t) = q ⊕ t v: ẏ = J v and ÿ(0) = J v̇ + J̇v with v̇ = 0 in the tangent (d/dt of J v at fixed v).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "romopt/control/osc_output.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"

namespace mb = romopt::multibody;
using namespace romopt::control;

namespace {

std::shared_ptr<romopt::robot::Robot> cassie() {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>("cassie", nlohmann::json::object());
}

OscOutputValue eval(const OscOutput& o, const mb::Model& m, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  mb::Data<double> d(m);
  mb::forwardKinematics<double>(m, d, q, v);
  mb::centerOfMass(m, d);
  mb::centerOfMassJacobian(m, d);
  OscOutputValue out;
  o.evaluate(m, d, q, v, out);
  return out;
}

/// y along q ⊕ t v (orientation outputs: the world rotation vector relative to R(0)).
Eigen::VectorXd position(const OscOutput& o, const OscOutputValue& val0, const OscOutputValue& val) {
  if (o.desired_size() == 4) return rotation_log(val.R * val0.R.transpose());
  return val.y;
}

void check(const OscOutput& o, const mb::Model& m, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const double h = 1e-6;
  const auto v0 = eval(o, m, q, v);
  auto at = [&](double t) {
    const Eigen::VectorXd qt = mb::integrate<double>(m, q, v, t);
    return eval(o, m, qt, v);
  };
  const auto vp = at(h), vm = at(-h);
  const Eigen::VectorXd ydot_fd = (position(o, v0, vp) - position(o, v0, vm)) / (2 * h);
  EXPECT_LT((ydot_fd - v0.ydot).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + v0.ydot.norm())) << o.name();
  // J̇v: d/dt (J(q(t)) v) at fixed v (the base's body-frame velocity held: integrate's convention,
  // which is the v̇ = 0 curve of the project's floating-base coordinates)
  const Eigen::VectorXd jdv_fd = (vp.J * v - vm.J * v) / (2 * h);
  EXPECT_LT((jdv_fd - v0.Jdotv).lpNorm<Eigen::Infinity>(), 1e-5 * (1 + v0.Jdotv.norm())) << o.name();
}

}  // namespace

TEST(OscOutput, CassieJacobiansAndBiasMatchFiniteDifferences) {
  auto robot = cassie();
  const auto& m = robot->model();
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  Eigen::VectorXd q = robot->standing_pose();
  Eigen::VectorXd v(robot->nv());
  for (int i = 0; i < v.size(); ++i) v[i] = g(rng);
  q.segment(3, 4) = Eigen::Vector4d(0.1, -0.05, 0.2, 1.0).normalized();
  const int pelvis = m.frameId(robot->spec().base_link);
  const auto& foot = robot->spec().feet[0];
  const int ff = m.frameId(foot.points[0].frame);
  const int toe_joint = robot->spec().joints.back().v_index;
  std::vector<std::unique_ptr<OscOutput>> outs;
  outs.push_back(com_output());
  outs.push_back(point_output(ff, foot.points[0].point, "toe"));
  outs.push_back(orientation_output(pelvis, "pelvis"));
  outs.push_back(joint_output(robot->spec().joints.back().q_index, toe_joint, "last joint"));
  outs.push_back(com_relative_point_output(ff, foot.points[0].point, "com - toe"));
  auto rotated = com_relative_point_output(ff, foot.points[0].point, "com - toe, heading frame");
  rotated->set_rotation(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  outs.push_back(std::move(rotated));
  for (const auto& o : outs) check(*o, m, q, v);
}

TEST(OscOutput, OrientationErrorIsTheRotationVector) {
  auto robot = cassie();
  const auto& m = robot->model();
  const int pelvis = m.frameId(robot->spec().base_link);
  auto o = orientation_output(pelvis, "pelvis");
  Eigen::VectorXd q = robot->standing_pose();
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(robot->nv());
  const auto val = eval(*o, m, q, v);
  const Eigen::Vector3d w(0.1, -0.2, 0.3);
  const Eigen::Quaterniond qd(Eigen::AngleAxisd(w.norm(), w.normalized()) * Eigen::Quaterniond(val.R));
  Eigen::VectorXd yd(4);
  yd << qd.x(), qd.y(), qd.z(), qd.w();
  EXPECT_LT((o->error(yd, val) - w).norm(), 1e-12);
  // the other side of the double cover gives the same error
  EXPECT_LT((o->error(-yd, val) - w).norm(), 1e-12);
}
