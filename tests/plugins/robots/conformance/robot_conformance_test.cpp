// Conformance suite over every robot plugin: what any Robot must satisfy.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "robot_test_util.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/statics.h"

namespace mb = romopt::multibody;
using romopt::robot::Robot;
using romopt::robot::testing::random_state;
using romopt::robot::testing::rel_err;

namespace {

std::shared_ptr<Robot> load(const std::string& name) {
  return romopt::plugin::Registry::global().create<Robot>(name);
}

class RobotConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { robot = load(GetParam()); }
  std::shared_ptr<Robot> robot;
};

TEST(RobotRegistry, EveryRobotPluginIsCovered) {
  const auto names = romopt::plugin::Registry::global().names(Robot::kKind);
  for (const auto& n : names)
    EXPECT_TRUE(n == "cassie" || n == "five_link") << "robot plugin '" << n << "' is not in the conformance suite";
  EXPECT_GE(names.size(), 2u);
}

TEST_P(RobotConformance, DimensionsAreConsistent) {
  const auto& s = robot->spec();
  const auto& m = robot->model();
  EXPECT_EQ(s.nq, m.nq);
  EXPECT_EQ(s.nv, m.nv);
  EXPECT_EQ(static_cast<int>(s.q_names.size()), s.nq);
  EXPECT_EQ(static_cast<int>(s.v_names.size()), s.nv);
  EXPECT_EQ(s.B.rows(), s.nv);
  EXPECT_EQ(s.B.cols(), s.nu);
  EXPECT_EQ(s.torque_limit.size(), s.nu);
  // B is a selection: one 1 per column, on an actuated joint's row, no row twice.
  EXPECT_DOUBLE_EQ(s.B.sum(), s.nu);
  for (int i = 0; i < s.nu; ++i) {
    EXPECT_DOUBLE_EQ(s.B(s.actuators[i].v_index, i), 1.0);
    EXPECT_GT(s.torque_limit[i], 0.0);
  }
  EXPECT_LE(s.B.rowwise().sum().maxCoeff(), 1.0);
  EXPECT_NEAR(s.total_mass(), m.totalMass(), 1e-12);
}

TEST_P(RobotConformance, ModelCarriesArmatureAndDamping) {
  const auto& s = robot->spec();
  const auto& m = robot->model();
  for (int k = 0; k < s.nv; ++k) {
    EXPECT_DOUBLE_EQ(m.v_armature[k], s.armature[k]) << s.v_names[k];
    EXPECT_DOUBLE_EQ(m.v_damping[k], s.damping[k]) << s.v_names[k];
  }
  // M(q) = M_without_armature(q) + diag(armature)
  mb::ModelOptions opt;
  opt.base = s.base_type;
  const mb::Model bare = mb::Model::fromUrdfString(s.urdf_text, opt, s.urdf_file);
  mb::Data<double> d1(m), d2(bare);
  Eigen::VectorXd q, v;
  random_state(*robot, 3, q, v);
  const Eigen::MatrixXd M1 = mb::crba<double>(m, d1, q);
  const Eigen::MatrixXd M2 = mb::crba<double>(bare, d2, q);
  EXPECT_LT((M1 - M2 - Eigen::MatrixXd(s.armature.asDiagonal())).norm(), 1e-12);
}

TEST_P(RobotConformance, FramesOfTheSpecExist) {
  const auto& s = robot->spec();
  for (const auto& f : s.feet) EXPECT_TRUE(robot->model().hasFrame(f.frame)) << f.frame;
  for (const auto& l : s.loop_closures) {
    EXPECT_TRUE(robot->model().hasFrame(l.frame_a));
    EXPECT_TRUE(robot->model().hasFrame(l.frame_b));
  }
  EXPECT_TRUE(robot->model().hasFrame(s.base_link));
  EXPECT_EQ(robot->contact_frame_ids().size(), s.contact_points().size());
  EXPECT_GT(s.friction_coefficient, 0.0);
}

TEST_P(RobotConformance, MirrorIsAnInvolution) {
  const auto& s = robot->spec();
  EXPECT_TRUE(s.mirror_q.is_involution());
  EXPECT_TRUE(s.mirror_v.is_involution());
  EXPECT_TRUE(s.mirror_u.is_involution());
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    EXPECT_EQ(robot->mirror_q(robot->mirror_q(q)), q);
    EXPECT_EQ(robot->mirror_v(robot->mirror_v(v)), v);
    Eigen::VectorXd u = Eigen::VectorXd::Random(robot->nu());
    EXPECT_EQ(robot->mirror_u(robot->mirror_u(u)), u);
  }
  // feet swap, and the mirror maps each foot's points onto the other foot's
  for (size_t f = 0; f < s.feet.size(); ++f) {
    const int g = s.mirror_feet[f];
    EXPECT_EQ(s.mirror_feet[g], static_cast<int>(f));
    EXPECT_EQ(s.feet[f].points.size(), s.feet[g].points.size());
  }
  // B commutes with the mirror: B (P_u u) = P_v (B u)
  const Eigen::MatrixXd Pv = s.mirror_v.matrix(), Pu = s.mirror_u.matrix();
  EXPECT_LT((s.B * Pu - Pv * s.B).norm(), 1e-15);
}

// The mirror is a reflection through the x-z plane: the mirrored state puts the image foot
// points at the reflected positions. Exact for the five-link; Cassie's URDF writes π/2 as
// 1.570796 in its joint origins, which breaks the symmetry by ~3e-7 rad.
TEST_P(RobotConformance, MirrorReflectsTheKinematics) {
  const auto& s = robot->spec();
  const auto& m = robot->model();
  const double tol = s.name == "cassie" ? 2e-6 : 1e-12;
  mb::Data<double> d(m), dm(m);
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    const Eigen::VectorXd qm = robot->mirror_q(q);
    const Eigen::VectorXd vm = robot->mirror_v(v);
    mb::forwardKinematics<double>(m, d, q, v);
    mb::forwardKinematics<double>(m, dm, qm, vm);
    const Eigen::Vector3d S(1, -1, 1);
    for (size_t f = 0; f < s.feet.size(); ++f) {
      const auto& foot = s.feet[f];
      const auto& img = s.feet[s.mirror_feet[f]];
      for (size_t k = 0; k < foot.points.size(); ++k) {
        const int fa = m.frameId(foot.frame), fb = m.frameId(img.frame);
        const Eigen::Vector3d p = mb::pointPosition<double>(m, d, fa, foot.points[k].point);
        const Eigen::Vector3d pm = mb::pointPosition<double>(m, dm, fb, img.points[k].point);
        EXPECT_LT((pm - S.asDiagonal() * p).norm(), tol) << foot.points[k].name;
        const Eigen::Vector3d w = mb::pointVelocity<double>(m, d, fa, foot.points[k].point);
        const Eigen::Vector3d wm = mb::pointVelocity<double>(m, dm, fb, img.points[k].point);
        EXPECT_LT((wm - S.asDiagonal() * w).norm(), 5 * tol) << foot.points[k].name;
      }
    }
  }
}

// M(mirror q) = P M(q) Pᵀ and h(mirror(q, v)) = P h(q, v), up to the model's own left/right
// asymmetry (Cassie's URDF has small inertial differences: pelvis CoM y offset, ...).
TEST_P(RobotConformance, MassMatrixAndBiasMirror) {
  const auto& s = robot->spec();
  const auto& m = robot->model();
  const double tol = s.name == "cassie" ? 5e-3 : 1e-12;
  const Eigen::MatrixXd P = s.mirror_v.matrix();
  mb::Data<double> d(m);
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    const Eigen::MatrixXd M = mb::crba<double>(m, d, q);
    const Eigen::VectorXd h = mb::bias<double>(m, d, q, v);
    const Eigen::MatrixXd Mm = mb::crba<double>(m, d, robot->mirror_q(q));
    const Eigen::VectorXd hm = mb::bias<double>(m, d, robot->mirror_q(q), robot->mirror_v(v));
    EXPECT_LT(rel_err(Mm, P * M * P.transpose()), tol) << "seed " << seed;
    EXPECT_LT(rel_err(hm, P * h), tol) << "seed " << seed;
  }
}

TEST_P(RobotConformance, MassMatrixIsSymmetricPositiveDefinite) {
  const auto& m = robot->model();
  mb::Data<double> d(m);
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    const Eigen::MatrixXd M = mb::crba<double>(m, d, q);
    EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  }
}

TEST_P(RobotConformance, NamedPosesAreWithinLimits) {
  const auto& s = robot->spec();
  EXPECT_FALSE(s.poses.empty());
  for (const auto& [name, q] : s.poses) {
    ASSERT_EQ(q.size(), s.nq) << name;
    for (const auto& j : s.joints) {
      EXPECT_GE(q[j.q_index], j.lower) << name << " " << j.name;
      EXPECT_LE(q[j.q_index], j.upper) << name << " " << j.name;
    }
  }
}

TEST_P(RobotConformance, StandingPoseHoldsEveryConstraintAndIsStaticallyFeasible) {
  const auto& s = robot->spec();
  const auto& m = robot->model();
  const Eigen::VectorXd q = robot->standing_pose();
  ASSERT_EQ(q.size(), s.nq);
  // joint limits
  for (const auto& j : s.joints) {
    EXPECT_GE(q[j.q_index], j.lower) << j.name;
    EXPECT_LE(q[j.q_index], j.upper) << j.name;
  }
  // the base at the requested height, upright
  mb::Data<double> d(m);
  mb::forwardKinematics<double>(m, d, q);
  const auto base = mb::framePose<double>(m, d, m.frameId(s.base_link));
  EXPECT_NEAR(base.p.z(), s.standing.pelvis_height, 1e-9);
  EXPECT_LT((base.R - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  // feet on the ground, flat; loop closures
  const auto set = robot->contact_constraints(s.standing.stance_feet, true);
  mb::ConstraintData<double> cd(m, set);
  mb::computeConstraints<double>(m, d, set, cd, q);
  int row = 0;
  for (const auto& c : set.contacts) {
    for (int k = 0; k < 3; ++k)
      if (c.axes[k]) {
        if (k == 2) {
          EXPECT_LT(std::abs(cd.phi[row]), 1e-9) << "contact height";
        }
        ++row;
      }
  }
  for (size_t i = 0; i < set.distances.size(); ++i) EXPECT_LT(std::abs(cd.phi[row + i]), 1e-9) << "loop closure " << i;
  for (int f : s.standing.stance_feet)
    if (s.feet[f].flat_axis) {
      const auto P = mb::framePose<double>(m, d, m.frameId(s.feet[f].frame));
      EXPECT_LT(std::abs((P.R * *s.feet[f].flat_axis).z()), 1e-9) << "foot " << s.feet[f].name << " flat";
    }
  // CoM over the support
  const Eigen::Vector3d com = mb::centerOfMass<double>(m, d);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (int f : s.standing.stance_feet)
    for (const auto& p : s.feet[f].points) {
      mean += mb::pointPosition<double>(m, d, m.frameId(p.frame), p.point);
      ++n;
    }
  mean /= n;
  EXPECT_LT(std::abs(com.x() - mean.x()), 1e-9);
  if (s.base_type == romopt::robot::BaseType::kFloating) {
    EXPECT_LT(std::abs(com.y() - mean.y()), 1e-9);
  }
  // statics: B u + Jᵀλ = g(q) with torques within limits, feet pushing on the ground
  const auto st = romopt::robot::static_torques(*robot, q, s.standing.stance_feet);
  EXPECT_LT(st.residual, 1e-8);
  EXPECT_TRUE(st.within_limits) << "max |u|/limit = " << st.max_limit_ratio;
  EXPECT_GT(st.min_normal_force, 0.0);
}

TEST_P(RobotConformance, StandingPoseIsSymmetric) {
  const Eigen::VectorXd q = robot->standing_pose();
  const Eigen::VectorXd qm = robot->mirror_q(q);
  // The mirrored standing pose is a standing pose too; with a symmetric guess the IK finds a
  // (nearly) symmetric one. Cassie's inertial asymmetry moves the CoM a little off centre.
  EXPECT_LT((qm - q).lpNorm<Eigen::Infinity>(), robot->spec().name == "cassie" ? 5e-2 : 1e-8);
}

INSTANTIATE_TEST_SUITE_P(AllRobots, RobotConformance, ::testing::Values("cassie", "five_link"),
                         [](const auto& info) { return info.param; });

}  // namespace
