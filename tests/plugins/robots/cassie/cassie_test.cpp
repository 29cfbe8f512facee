// Cassie-specific checks: the numbers of ../shared/reference/FACTS.md.
#include <gtest/gtest.h>

#include "robot_test_util.h"
#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/statics.h"

namespace mb = romopt::multibody;
using romopt::robot::Robot;

namespace {

std::shared_ptr<Robot> cassie(const nlohmann::json& options = nlohmann::json::object()) {
  return romopt::plugin::Registry::global().create<Robot>("cassie", options);
}

TEST(Cassie, DimensionsMassAndLinks) {
  const auto r = cassie();
  EXPECT_EQ(r->nq(), 19);
  EXPECT_EQ(r->nv(), 18);
  EXPECT_EQ(r->nu(), 10);
  EXPECT_NEAR(r->spec().total_mass(), 33.005, 5e-4);
  EXPECT_NEAR(r->model().totalMass(), 33.0052, 1e-9);
  EXPECT_EQ(r->spec().links().size(), 23u);
  EXPECT_EQ(r->spec().base_type, romopt::robot::BaseType::kFloating);
  EXPECT_EQ(r->spec().feet.size(), 2u);
  EXPECT_EQ(r->spec().contact_points().size(), 4u);
  EXPECT_EQ(r->spec().loop_closures.size(), 2u);
  EXPECT_DOUBLE_EQ(r->spec().friction_coefficient, 0.8);
}

TEST(Cassie, JointOrderLimitsAndDamping) {
  const auto robot = cassie();
  const auto& s = robot->spec();
  const std::vector<std::string> order = {"hip_roll_left",  "hip_yaw_left",  "hip_pitch_left",  "knee_left",
                                          "ankle_joint_left", "toe_left",    "hip_roll_right",  "hip_yaw_right",
                                          "hip_pitch_right", "knee_right",   "ankle_joint_right", "toe_right"};
  ASSERT_EQ(s.joints.size(), order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(s.joints[i].name, order[i]);
    EXPECT_EQ(s.joints[i].q_index, 7 + static_cast<int>(i));
    EXPECT_EQ(s.joints[i].v_index, 6 + static_cast<int>(i));
  }
  auto lim = [&](const std::string& n) {
    const auto& j = s.joints[s.joint_index(n)];
    return std::pair{j.lower, j.upper};
  };
  EXPECT_EQ(lim("hip_roll_left"), std::pair(-0.262, 0.393));
  EXPECT_EQ(lim("hip_roll_right"), std::pair(-0.393, 0.262));
  EXPECT_EQ(lim("hip_yaw_right"), std::pair(-0.393, 0.393));
  EXPECT_EQ(lim("hip_pitch_left"), std::pair(-0.873, 1.396));
  EXPECT_EQ(lim("knee_right"), std::pair(-2.862, -0.646));
  EXPECT_EQ(lim("ankle_joint_left"), std::pair(0.8, 3.0));
  EXPECT_EQ(lim("toe_right"), std::pair(-2.8, 0.0));
  for (const auto& j : s.joints) EXPECT_DOUBLE_EQ(j.damping, j.name.rfind("ankle_joint", 0) == 0 ? 0.1 : 1.0) << j.name;
}

TEST(Cassie, ActuatorsGearsRotorsAndTorqueLimits) {
  const auto urdf = cassie();
  const auto motor = cassie({{"torque_limits", "motor"}});
  const auto& s = urdf->spec();
  ASSERT_EQ(s.nu, 10);
  for (int i = 0; i < s.nu; ++i) {
    const auto& a = s.actuators[i];
    EXPECT_DOUBLE_EQ(a.torque_limit, 300.0);
    double gear = 0, rotor = 0, joint_limit = 0;
    if (a.joint.rfind("hip_roll", 0) == 0 || a.joint.rfind("hip_yaw", 0) == 0) gear = 25, rotor = 61e-6, joint_limit = 112.5;
    if (a.joint.rfind("hip_pitch", 0) == 0 || a.joint.rfind("knee", 0) == 0) gear = 16, rotor = 365e-6, joint_limit = 195.2;
    if (a.joint.rfind("toe", 0) == 0) gear = 50, rotor = 4.9e-6, joint_limit = 45.0;
    EXPECT_DOUBLE_EQ(a.gear_ratio, gear) << a.name;
    EXPECT_DOUBLE_EQ(a.rotor_inertia, rotor) << a.name;
    EXPECT_NEAR(motor->spec().actuators[i].torque_limit, joint_limit, 1e-9) << a.name;
    EXPECT_NEAR(motor->spec().torque_limit[i], joint_limit, 1e-9) << a.name;
    // reflected inertia on M's diagonal: 0.0381, 0.0934, 0.01225 kg·m²
    EXPECT_NEAR(urdf->model().v_armature[a.v_index], rotor * gear * gear, 1e-15);
  }
  EXPECT_NEAR(s.armature[s.joints[s.joint_index("knee_left")].v_index], 0.09344, 1e-12);
  EXPECT_DOUBLE_EQ(s.armature[s.joints[s.joint_index("ankle_joint_left")].v_index], 0.0);
}

// FACTS.md: Pinocchio 3's diagonal of M at the neutral configuration, without rotor inertia.
TEST(Cassie, MassMatrixDiagonalMatchesPinocchioAtNeutral) {
  const auto r = cassie();
  mb::ModelOptions opt;
  opt.base = mb::BaseType::kFloating;
  const mb::Model bare = mb::Model::fromUrdfString(r->spec().urdf_text, opt, "cassie.urdf");
  mb::Data<double> d(bare);
  const Eigen::MatrixXd M = mb::crba<double>(bare, d, bare.neutral());
  const double ref[18] = {33.0052, 33.0052, 33.0052, 3.68692,  3.23476, 0.781029, 1.53571, 0.0395902, 1.13811,
                          0.768042, 0.115676, 0.00131458, 1.53573, 0.0396089, 1.13811, 0.768042, 0.115676, 0.00131458};
  for (int i = 0; i < 18; ++i) EXPECT_NEAR(M(i, i), ref[i], 1e-4 * std::max(1.0, ref[i])) << "M(" << i << "," << i << ")";
  // rounding of the reference: each printed to 6 significant digits
  for (int i = 0; i < 18; ++i) EXPECT_NEAR(M(i, i), ref[i], 6e-6 * ref[i] + 1e-8) << i;
}

TEST(Cassie, StandingPosesAcrossTheTaskHeights) {
  const auto r = cassie({{"torque_limits", "motor"}});
  const auto& s = r->spec();
  const auto& m = r->model();
  for (double h : {0.8, 0.9, 0.95, 1.03}) {
    const Eigen::VectorXd q = r->standing_pose(h);
    mb::Data<double> d(m);
    const auto set = r->contact_constraints({0, 1}, true);
    mb::ConstraintData<double> cd(m, set);
    mb::computeConstraints<double>(m, d, set, cd, q);
    // contact heights (rows 2, 5, 8, 11) and both achilles rods
    for (int row : {2, 5, 8, 11, 12, 13}) EXPECT_LT(std::abs(cd.phi[row]), 1e-9) << "h " << h << " row " << row;
    EXPECT_NEAR(q[2], h, 1e-9);
    // achilles rod length directly
    mb::forwardKinematics<double>(m, d, q);
    for (const auto& l : s.loop_closures) {
      const Eigen::Vector3d pa = mb::pointPosition<double>(m, d, m.frameId(l.frame_a), l.point_a);
      const Eigen::Vector3d pb = mb::pointPosition<double>(m, d, m.frameId(l.frame_b), l.point_b);
      EXPECT_NEAR((pa - pb).norm(), 0.5012, 1e-9);
    }
    const auto st = romopt::robot::static_torques(*r, q, {0, 1});
    EXPECT_LT(st.residual, 1e-8);
    EXPECT_TRUE(st.within_limits) << "h " << h << ": max |u|/limit " << st.max_limit_ratio;
    EXPECT_GT(st.min_normal_force, 0.0) << "h " << h;
    // the vertical contact forces carry the weight
    double fz = 0;
    for (int row : {2, 5, 8, 11}) fz += st.lambda[row];
    EXPECT_NEAR(fz, m.totalMass() * 9.80665, 1e-6);
  }
}

TEST(Cassie, RejectsBadOptions) {
  EXPECT_THROW(cassie({{"torque_limits", "nope"}}), romopt::InputError);
  EXPECT_THROW(cassie({{"pelvis_height", 1.5}}), romopt::InputError);
  EXPECT_THROW(cassie({{"unknown_option", 1}}), romopt::InputError);
}

TEST(Cassie, MirrorMapIsTheFactsOne) {
  const auto robot = cassie();
  const auto& s = robot->spec();
  // q: base y, qx, qz flipped; hip roll/yaw flipped; left/right swapped
  std::vector<double> qsign(19, 1.0);
  for (int i : {1, 3, 5, 7, 8, 13, 14}) qsign[i] = -1.0;
  std::vector<double> vsign(18, 1.0);
  for (int i : {1, 3, 5, 6, 7, 12, 13}) vsign[i] = -1.0;
  for (int i = 0; i < 19; ++i) {
    EXPECT_EQ(s.mirror_q.sign[i], qsign[i]) << s.q_names[i];
    EXPECT_EQ(s.mirror_q.index[i], i < 7 ? i : (i < 13 ? i + 6 : i - 6)) << s.q_names[i];
  }
  for (int i = 0; i < 18; ++i) {
    EXPECT_EQ(s.mirror_v.sign[i], vsign[i]) << s.v_names[i];
    EXPECT_EQ(s.mirror_v.index[i], i < 6 ? i : (i < 12 ? i + 6 : i - 6)) << s.v_names[i];
  }
}

}  // namespace
