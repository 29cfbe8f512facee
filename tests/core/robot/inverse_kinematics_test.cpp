// Inverse kinematics on the five-link walker's and Cassie's spec (built without the plugins).
#include <gtest/gtest.h>

#include "romopt/multibody/multibody.h"
#include "romopt/robot/inverse_kinematics.h"
#include "romopt/robot/robot.h"

namespace mb = romopt::multibody;
using namespace romopt::robot;

namespace {

SpecRobot five_link() {
  return SpecRobot(load_robot_spec(std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/five_link/five_link.spec.json"));
}

TEST(InverseKinematics, ReachesAPointTargetWithinBounds) {
  const SpecRobot r = five_link();
  const auto& m = r.model();
  InverseKinematics ik(r);
  const int shin = m.frameId("left_shin");
  const Eigen::Vector3d foot(0, 0, -0.5);
  // hip fixed at (0, 0.9), torso upright; the foot to (0.3, 0.1)
  ik.add_point_position(m.frameId("torso"), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.9), {true, false, true}, kHard);
  ik.add_frame_orientation(m.frameId("torso"), Eigen::Matrix3d::Identity(), {false, true, false}, kHard);
  ik.add_point_position(shin, foot, Eigen::Vector3d(0.3, 0, 0.1), {true, false, true}, 1.0);
  Eigen::VectorXd q0 = r.spec().neutral_q();
  q0[1] = 0.9;
  const IkResult res = ik.solve(q0);
  ASSERT_TRUE(res.success) << res.message;
  mb::Data<double> d(m);
  mb::forwardKinematics<double>(m, d, res.q);
  const Eigen::Vector3d p = mb::pointPosition<double>(m, d, shin, foot);
  EXPECT_NEAR(p.x(), 0.3, 1e-8);
  EXPECT_NEAR(p.z(), 0.1, 1e-8);
  EXPECT_NEAR(res.q[1], 0.9, 1e-11);
  EXPECT_LT(res.constraint_violation, 1e-11);
  for (const auto& j : r.spec().joints) {
    EXPECT_GE(res.q[j.q_index], j.lower);
    EXPECT_LE(res.q[j.q_index], j.upper);
  }
}

TEST(InverseKinematics, RespectsBoundsOnAnUnreachableTarget) {
  const SpecRobot r = five_link();
  const auto& m = r.model();
  InverseKinematics ik(r);
  // Foot far in front: the hip hits its upper limit (π/2) and the knee its lower one.
  ik.add_point_position(m.frameId("torso"), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.0), {true, false, true}, kHard);
  ik.add_frame_orientation(m.frameId("torso"), Eigen::Matrix3d::Identity(), {false, true, false}, kHard);
  ik.add_point_position(m.frameId("left_shin"), Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(-3.0, 0, 1.0),
                        {true, false, true}, 1.0);
  Eigen::VectorXd q0 = r.spec().neutral_q();
  q0[1] = 1.0;
  q0[4] = 0.3;
  const IkResult res = ik.solve(q0);
  EXPECT_TRUE(res.within_bounds) << res.message;
  EXPECT_NEAR(res.q[3], M_PI / 2, 1e-6);
  EXPECT_NEAR(res.q[4], 5 * M_PI / 180, 1e-6);
}

TEST(InverseKinematics, CassieLoopClosuresAndCom) {
  const SpecRobot r(load_robot_spec(std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/cassie/cassie.spec.json"));
  const auto& m = r.model();
  const auto& s = r.spec();
  InverseKinematics ik(r);
  for (const auto& l : s.loop_closures)
    ik.add_distance(m.frameId(l.frame_a), l.point_a, m.frameId(l.frame_b), l.point_b, l.distance, kHard);
  ik.add_com_position(Eigen::Vector3d(0.02, 0.0, 0.9), kXYZ, kHard);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(s.nv);
  w.tail(12).setConstant(0.1);
  const Eigen::VectorXd q0 = r.pose("nominal_crouch");
  ik.add_posture(q0, w);
  const IkResult res = ik.solve(q0);
  ASSERT_TRUE(res.success) << res.message;
  EXPECT_EQ(ik.num_constraints(), 5);
  mb::Data<double> d(m);
  mb::forwardKinematics<double>(m, d, res.q);
  EXPECT_LT((mb::centerOfMass<double>(m, d) - Eigen::Vector3d(0.02, 0, 0.9)).norm(), 1e-10);
  for (const auto& l : s.loop_closures) {
    const Eigen::Vector3d pa = mb::pointPosition<double>(m, d, m.frameId(l.frame_a), l.point_a);
    const Eigen::Vector3d pb = mb::pointPosition<double>(m, d, m.frameId(l.frame_b), l.point_b);
    EXPECT_NEAR((pa - pb).norm(), l.distance, 1e-10);
  }
  EXPECT_NEAR(res.q.segment<4>(3).norm(), 1.0, 1e-14);
}

}  // namespace
