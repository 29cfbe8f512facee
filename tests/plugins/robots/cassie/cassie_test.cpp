// Cassie-specific checks: the numbers of ../shared/reference/FACTS.md.
#include <gtest/gtest.h>

#include <tuple>

#include <Eigen/Geometry>

#include "robot_test_util.h"
#include "romopt/common/error.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/statics.h"
#include "romopt/robot/symmetrize.h"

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

// Standing on a 20-degree incline (evaluate's C2 on slopes): feet flat on the plane, pelvis upright
// above the origin, the CoM vertically over the support, loop closures held, and the pose
// statically balanced within friction and torque limits.
TEST(Cassie, StandingPoseOnAnIncline) {
  const auto r = cassie({{"torque_limits", "motor"}});
  const auto& s = r->spec();
  const auto& m = r->model();
  for (double slope : {0.35, -0.35}) {
    const Eigen::Vector3d n(-std::sin(slope), 0, std::cos(slope));  // rising along +x for slope > 0
    const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
    const auto res = romopt::robot::solve_standing_pose(*r, 0.8, R);
    ASSERT_TRUE(res.success) << res.message;
    const Eigen::VectorXd& q = res.q;
    mb::Data<double> d(m);
    mb::forwardKinematics<double>(m, d, q);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    int count = 0;
    for (const auto& foot : s.feet)
      for (const auto& pt : foot.points) {
        const Eigen::Vector3d p = mb::pointPosition<double>(m, d, m.frameId(foot.frame), pt.point);
        EXPECT_NEAR(n.dot(p), 0.0, 1e-9) << "slope " << slope;  // on the plane
        centre += p;
        ++count;
      }
    centre /= count;
    const Eigen::Vector3d com = mb::centerOfMass<double>(m, d);
    EXPECT_NEAR(com.x(), centre.x(), 1e-6) << "slope " << slope;
    EXPECT_NEAR(com.y(), centre.y(), 1e-6);
    EXPECT_NEAR(q[0], 0.0, 1e-9);
    EXPECT_NEAR(q[1], 0.0, 1e-9);
    EXPECT_NEAR(q[2], 0.8, 1e-9);
    const Eigen::Matrix3d Rb = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).toRotationMatrix();
    EXPECT_LT((Rb - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);  // upright
    for (const auto& l : s.loop_closures) {
      const Eigen::Vector3d pa = mb::pointPosition<double>(m, d, m.frameId(l.frame_a), l.point_a);
      const Eigen::Vector3d pb = mb::pointPosition<double>(m, d, m.frameId(l.frame_b), l.point_b);
      EXPECT_NEAR((pa - pb).norm(), l.distance, 1e-9);
    }
    // held by the motors within their limits, every contact force inside the friction cone
    const auto st = romopt::robot::static_torques(*r, q, {0, 1});
    EXPECT_LT(st.residual, 1e-8);
    EXPECT_TRUE(st.within_limits) << "slope " << slope << ": max |u|/limit " << st.max_limit_ratio;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d f = st.lambda.segment<3>(3 * c);
      const double fn = f.dot(n), ft = (f - fn * n).norm();
      EXPECT_GT(fn, 0.0) << "slope " << slope << " point " << c;
      EXPECT_LT(ft, s.friction_coefficient * fn) << "slope " << slope << " point " << c;
    }
  }
  // the identity is the flat pose; a planar robot cannot stand on an incline this way
  EXPECT_LT((romopt::robot::solve_standing_pose(*r, 0.9, Eigen::Matrix3d::Identity()).q - r->standing_pose(0.9))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  const auto five = romopt::plugin::Registry::global().create<Robot>("five_link", nlohmann::json::object());
  EXPECT_THROW(romopt::robot::solve_standing_pose(*five, 0.8, Eigen::Matrix3d(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()))),
               romopt::InputError);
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

// `"symmetric": true` changes exactly what docs/robots.md says (measured there): joint-origin
// rotations by ≤ 4.7e-7 rad (1.570796 → π/2), CoMs by ≤ 1.14 mm (tarsus + heel spring z), the
// pelvis CoM y (0.346 mm) and Ixy, Iyz (≤ 5.2e-4 kg·m²), leg inertias by ≤ 2.7e-5 kg·m²; no mass,
// joint offset, axis, contact or loop-closure point moves.
TEST(Cassie, SymmetricOptionChangesOnlyTheDocumentedParameters) {
  const auto ref = cassie();
  const auto sym = cassie({{"symmetric", true}});
  EXPECT_FALSE(ref->spec().symmetrized);
  EXPECT_TRUE(sym->spec().symmetrized);
  const auto& a = ref->model();
  const auto& b = sym->model();
  EXPECT_NEAR(b.totalMass(), 33.005, 1e-3);
  EXPECT_NEAR(b.totalMass(), a.totalMass(), 1e-12);
  ASSERT_EQ(a.nbodies(), b.nbodies());
  double max_com = 0, max_rot = 0, max_leg_inertia = 0;
  for (int i = 0; i < a.nbodies(); ++i) {
    const auto& x = a.bodies[i];
    const auto& y = b.bodies[i];
    EXPECT_LE(std::abs(x.mass - y.mass), 1e-15) << x.name;
    EXPECT_LE((x.p_parent - y.p_parent).norm(), 1e-15) << x.name;
    EXPECT_LE((x.axis - y.axis).norm(), 1e-15) << x.name;
    max_com = std::max(max_com, (x.com - y.com).norm());
    max_rot = std::max(max_rot, (x.R_parent - y.R_parent).norm() / std::sqrt(2.0));  // ≈ angle
    if (i > 0) max_leg_inertia = std::max(max_leg_inertia, (x.inertia_com - y.inertia_com).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(max_com, 1.14e-3);
  EXPECT_GE(max_com, 1.13e-3);
  EXPECT_LE(max_rot, 4.7e-7);
  EXPECT_LE(max_leg_inertia, 2.7e-5);
  // the pelvis: CoM y and Ixy, Iyz zeroed, nothing else
  const auto& p0 = a.bodies[0];
  const auto& p1 = b.bodies[0];
  EXPECT_EQ(p1.com.y(), 0.0);
  EXPECT_EQ(p1.inertia_com(0, 1), 0.0);
  EXPECT_EQ(p1.inertia_com(1, 2), 0.0);
  EXPECT_NEAR(p0.com.y(), 0.000346, 1e-12);
  EXPECT_NEAR(p1.com.x(), p0.com.x(), 1e-15);
  EXPECT_NEAR(p1.com.z(), p0.com.z(), 1e-15);
  // (the inertia about the CoM changes by m·Δ(com) terms too: ≤ 10.33 · 0.000346 · 0.0507)
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (!((r == 0 && c == 1) || (r == 1 && c == 0) || (r == 1 && c == 2) || (r == 2 && c == 1))) {
        EXPECT_NEAR(p1.inertia_com(r, c), p0.inertia_com(r, c), 2e-6) << r << c;
      }
  EXPECT_LE((p1.inertia_com - p0.inertia_com).cwiseAbs().maxCoeff(), 5.2e-4);
  // points and distances of the spec unchanged
  for (size_t f = 0; f < 2; ++f)
    for (size_t k = 0; k < 2; ++k)
      EXPECT_LE((ref->spec().feet[f].points[k].point - sym->spec().feet[f].points[k].point).norm(), 1e-15);
  for (size_t l = 0; l < 2; ++l) {
    EXPECT_LE((ref->spec().loop_closures[l].point_a - sym->spec().loop_closures[l].point_a).norm(), 1e-15);
    EXPECT_LE((ref->spec().loop_closures[l].point_b - sym->spec().loop_closures[l].point_b).norm(), 1e-15);
    EXPECT_EQ(ref->spec().loop_closures[l].distance, sym->spec().loop_closures[l].distance);
  }
  // the report says the same
  const auto rep = romopt::robot::symmetrize(ref->spec(), ref->model()).report;
  EXPECT_EQ(rep.max_com_body, "tarsus_left");
  EXPECT_EQ(rep.max_inertia_body, "pelvis");
  EXPECT_NEAR(rep.max_inertia, 5.156e-4, 1e-12);
  EXPECT_EQ(rep.max_mass, 0.0);
}

// The reference model's mirror error, documented in docs/robots.md (max over 200 random states:
// 4.2e-4 relative in M, 5.5e-4 in h; 6.7e-7 m at the feet); the conformance suite shows it is
// explained by the symmetrization's changes. The symmetric model mirrors to round-off.
TEST(Cassie, MirrorErrorOfTheReferenceModelIsTheDocumentedOne) {
  const auto ref = cassie();
  const auto sym = cassie({{"symmetric", true}});
  const Eigen::MatrixXd P = ref->spec().mirror_v.matrix();
  double eM = 0, eh = 0, sM = 0, sh = 0;
  for (const auto& [r, eMax, ehMax] : {std::tuple{ref, &eM, &eh}, std::tuple{sym, &sM, &sh}}) {
    const auto& m = r->model();
    mb::Data<double> d(m);
    for (unsigned seed = 0; seed < 20; ++seed) {
      Eigen::VectorXd q, v;
      romopt::robot::testing::random_state(*r, seed, q, v);
      const Eigen::MatrixXd M = mb::crba<double>(m, d, q);
      const Eigen::VectorXd h = mb::bias<double>(m, d, q, v);
      const Eigen::MatrixXd Mm = mb::crba<double>(m, d, r->mirror_q(q));
      const Eigen::VectorXd hm = mb::bias<double>(m, d, r->mirror_q(q), r->mirror_v(v));
      *eMax = std::max(*eMax, (Mm - P * M * P).norm() / M.norm());
      *ehMax = std::max(*ehMax, (hm - P * h).norm() / h.norm());
    }
  }
  EXPECT_LE(eM, 4.2e-4);
  EXPECT_GE(eM, 1e-4);
  EXPECT_LE(eh, 5.5e-4);
  EXPECT_GE(eh, 1e-4);
  EXPECT_LT(sM, 1e-14);
  EXPECT_LT(sh, 1e-14);
}

}  // namespace
