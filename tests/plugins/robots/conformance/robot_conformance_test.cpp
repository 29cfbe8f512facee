// Conformance suite over every robot plugin: what any Robot must satisfy.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdio>

#include "robot_test_util.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "romopt/robot/statics.h"
#include "romopt/robot/symmetrize.h"

namespace mb = romopt::multibody;
using romopt::robot::Robot;
using romopt::robot::testing::random_state;
using romopt::robot::testing::rel_err;

namespace {

/// One robot plugin with options. `exact_mirror`: the model is exactly left/right symmetric, so
/// the mirror holds to round-off; every robot plugin needs such an instance. The others (Cassie's
/// reference-faithful model) must show that their mirror error is explained by symmetrize()'s
/// parameter changes.
struct Instance {
  std::string label, plugin;
  nlohmann::json options;
  bool exact_mirror;
};

void PrintTo(const Instance& i, std::ostream* os) { *os << i.label; }

const std::vector<Instance>& instances() {
  static const std::vector<Instance> all = {
      {"cassie", "cassie", nlohmann::json::object(), false},
      {"cassie_symmetric", "cassie", {{"symmetric", true}}, true},
      {"five_link", "five_link", nlohmann::json::object(), true},
  };
  return all;
}

class RobotConformance : public ::testing::TestWithParam<Instance> {
 protected:
  void SetUp() override {
    robot = romopt::plugin::Registry::global().create<Robot>(GetParam().plugin, GetParam().options);
  }
  std::shared_ptr<Robot> robot;
};

/// The symmetrized robot of a (not exactly symmetric) robot.
std::shared_ptr<Robot> symmetrized(const Robot& r, romopt::robot::SymmetrizeReport* report = nullptr) {
  auto sym = romopt::robot::symmetrize(r.spec(), r.model());
  if (report) *report = sym.report;
  return std::make_shared<romopt::robot::SpecRobot>(std::move(sym.spec), std::move(sym.model));
}

TEST(RobotRegistry, EveryRobotPluginIsCovered) {
  const auto names = romopt::plugin::Registry::global().names(Robot::kKind);
  for (const auto& n : names) {
    bool covered = false, exact = false;
    for (const auto& i : instances())
      if (i.plugin == n) {
        covered = true;
        exact = exact || i.exact_mirror;
      }
    EXPECT_TRUE(covered) << "robot plugin '" << n << "' is not in the conformance suite";
    EXPECT_TRUE(exact) << "robot plugin '" << n << "' has no exactly mirror-symmetric instance in the suite";
  }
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
  mb::Model bare = mb::Model::fromUrdfString(s.urdf_text, opt, s.urdf_file);
  if (s.symmetrized) bare = romopt::robot::symmetrize(s, bare).model;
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

// The mirror is a reflection S = diag(1, −1, 1) through the x-z plane: the mirrored state puts
// the image foot points at the reflected positions, exactly for a mirror-exact model.
TEST_P(RobotConformance, MirrorReflectsTheKinematics) {
  if (!GetParam().exact_mirror) GTEST_SKIP() << "not mirror-exact: see MirrorErrorOfTheKinematicsIsExplained";
  const auto& s = robot->spec();
  const auto& m = robot->model();
  mb::Data<double> d(m), dm(m);
  const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    mb::forwardKinematics<double>(m, d, q, v);
    mb::forwardKinematics<double>(m, dm, Eigen::VectorXd(robot->mirror_q(q)), Eigen::VectorXd(robot->mirror_v(v)));
    for (size_t f = 0; f < s.feet.size(); ++f) {
      const auto& foot = s.feet[f];
      const auto& img = s.feet[s.mirror_feet[f]];
      for (size_t k = 0; k < foot.points.size(); ++k) {
        const int fa = m.frameId(foot.frame), fb = m.frameId(img.frame);
        const Eigen::Vector3d p = mb::pointPosition<double>(m, d, fa, foot.points[k].point);
        const Eigen::Vector3d pm = mb::pointPosition<double>(m, dm, fb, img.points[k].point);
        EXPECT_LT((pm - S * p).norm(), 1e-12) << foot.points[k].name;
        const Eigen::Vector3d w = mb::pointVelocity<double>(m, d, fa, foot.points[k].point);
        const Eigen::Vector3d wm = mb::pointVelocity<double>(m, dm, fb, img.points[k].point);
        EXPECT_LT((wm - S * w).norm(), 1e-12) << foot.points[k].name;
      }
    }
    // loop closure i at q has the residual of its image at mirror(q)
    const auto set = robot->loop_closure_constraints();
    if (set.distances.empty()) continue;
    mb::ConstraintData<double> cd(m, set), cdm(m, set);
    mb::computeConstraints<double>(m, d, set, cd, q);
    mb::computeConstraints<double>(m, dm, set, cdm, Eigen::VectorXd(robot->mirror_q(q)));
    for (int i = 0; i < cd.phi.size(); ++i) {
      double best = 1e300;
      for (int j = 0; j < cdm.phi.size(); ++j) best = std::min(best, std::abs(cd.phi[i] - cdm.phi[j]));
      EXPECT_LT(best, 1e-12) << "loop closure " << i;
    }
  }
}

// A model that is not mirror-exact: its mirror error is at most its distance to the
// symmetrized model (which is exact) at q and at mirror(q), and that distance is bounded by the
// symmetrization's changes: a placement rotated by δ_b (joint axis by α_b) moves a point at r_b
// from the joint by at most (δ_b + 2 α_b) r_b (first order), offsets and points move as reported.
TEST_P(RobotConformance, MirrorErrorOfTheKinematicsIsExplained) {
  const auto& s = robot->spec();
  const auto& m = robot->model();
  romopt::robot::SymmetrizeReport rep;
  const auto sym = symmetrized(*robot, &rep);
  const auto& ms = sym->model();
  const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
  mb::Data<double> d(m), dm(m), ds(ms), dsm(ms);
  double worst = 0;
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    const Eigen::VectorXd qm = robot->mirror_q(q);
    mb::forwardKinematics<double>(m, d, q);
    mb::forwardKinematics<double>(m, dm, qm);
    mb::forwardKinematics<double>(ms, ds, q);
    mb::forwardKinematics<double>(ms, dsm, qm);
    for (size_t f = 0; f < s.feet.size(); ++f) {
      const size_t g = s.mirror_feet[f];
      for (size_t k = 0; k < s.feet[f].points.size(); ++k) {
        const auto& a = s.feet[f].points[k];
        const auto& b = s.feet[g].points[k];
        const int fa = m.frameId(a.frame), fb = m.frameId(b.frame);
        // the bound on ‖p_ref − p_sym‖ for a point on frame `fr` at state data `dd`
        auto bound = [&](int fr, const Eigen::Vector3d& pt, const mb::Data<double>& dd) {
          const Eigen::Vector3d x = mb::pointPosition<double>(m, dd, fr, pt);
          double e = rep.max_point + rep.max_frame_rotation * (pt.norm() + m.frames[fr].p.norm());
          for (int body = m.frames[fr].body; body >= 0; body = m.bodies[body].parent) {
            const auto& c = rep.bodies[body];
            e += c.offset + (c.rotation + 2 * c.axis) * (x - dd.op[body]).norm();
          }
          return 1.01 * e + 1e-12;
        };
        const Eigen::Vector3d p = mb::pointPosition<double>(m, d, fa, a.point);
        const Eigen::Vector3d pm = mb::pointPosition<double>(m, dm, fb, b.point);
        const Eigen::Vector3d ps = mb::pointPosition<double>(ms, ds, fa, sym->spec().feet[f].points[k].point);
        const Eigen::Vector3d psm = mb::pointPosition<double>(ms, dsm, fb, sym->spec().feet[g].points[k].point);
        EXPECT_LT((psm - S * ps).norm(), 1e-12) << "the symmetrized model is exact";
        EXPECT_LE((p - ps).norm(), bound(fa, a.point, d)) << a.name;
        EXPECT_LE((pm - psm).norm(), bound(fb, b.point, dm)) << b.name;
        const double err = (pm - S * p).norm();
        EXPECT_LE(err, (p - ps).norm() + (pm - psm).norm() + 1e-12) << a.name;
        worst = std::max(worst, err);
      }
    }
  }
  RecordProperty("max_mirror_error_m", std::to_string(worst));
  if (GetParam().exact_mirror) {
    EXPECT_LT(worst, 1e-12);
  }
}

// M(mirror q) = P M(q) Pᵀ and h(mirror(q, v)) = P h(q, v) to round-off on a mirror-exact model.
TEST_P(RobotConformance, MassMatrixAndBiasMirror) {
  if (!GetParam().exact_mirror) GTEST_SKIP() << "not mirror-exact: see MirrorErrorOfMAndHIsExplained";
  const auto& s = robot->spec();
  const auto& m = robot->model();
  const Eigen::MatrixXd P = s.mirror_v.matrix();
  mb::Data<double> d(m);
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    const Eigen::MatrixXd M = mb::crba<double>(m, d, q);
    const Eigen::VectorXd h = mb::bias<double>(m, d, q, v);
    const Eigen::MatrixXd Mm = mb::crba<double>(m, d, robot->mirror_q(q));
    const Eigen::VectorXd hm = mb::bias<double>(m, d, robot->mirror_q(q), robot->mirror_v(v));
    EXPECT_LT(rel_err(Mm, P * M * P.transpose()), 1e-12) << "seed " << seed;
    EXPECT_LT(rel_err(hm, P * h), 1e-12) << "seed " << seed;
  }
}

/// World-aligned spatial inertia [linear; angular] of body b about its origin.
Eigen::Matrix<double, 6, 6> spatial_inertia(const mb::Body& b, const mb::Data<double>& d, int i) {
  const Eigen::Vector3d c = d.oR[i] * b.com;
  const Eigen::Matrix3d I = d.oR[i] * b.inertia_com * d.oR[i].transpose();
  Eigen::Matrix3d cx;
  cx << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  Eigen::Matrix<double, 6, 6> Y;
  Y << b.mass * Eigen::Matrix3d::Identity(), -b.mass * cx, b.mass * cx,
      I + b.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  return Y;
}

// A model that is not mirror-exact: M and h are linear in the inertias, so on the symmetrized
// kinematics with the model's own inertias ("kin"), the mirror error is exactly twice the distance
// to the symmetrized model, E = M_kin(mirror q) − P M_kin(q) P = 2 P (M_sym(q) − M_kin(q)) P, and
// ‖M_sym − M_kin‖ = ‖Σ_b J_bᵀ ΔY_b J_b‖ ≤ Σ_b ‖ΔY_b‖ ‖J_b‖² with ΔY_b the change of body b's
// spatial inertia. What remains, M − M_kin, comes from the snapped rotations only.
TEST_P(RobotConformance, MirrorErrorOfMAndHIsExplained) {
  const auto& s = robot->spec();
  const auto& m = robot->model();
  romopt::robot::SymmetrizeReport rep;
  const auto sym = symmetrized(*robot, &rep);
  const auto& ms = sym->model();
  mb::Model kin = ms;
  for (int b = 0; b < kin.nbodies(); ++b) {
    kin.bodies[b].mass = m.bodies[b].mass;
    kin.bodies[b].com = m.bodies[b].com;
    kin.bodies[b].inertia_com = m.bodies[b].inertia_com;
  }
  double snapped = 0;  // Σ_b δ_b + 2 α_b
  for (const auto& c : rep.bodies) snapped += c.rotation + 2 * c.axis;
  const Eigen::MatrixXd P = s.mirror_v.matrix();
  mb::Data<double> d(m), dk(kin), ds(ms);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, m.nv);
  double worst_M = 0, worst_h = 0;
  for (unsigned seed = 0; seed < 5; ++seed) {
    Eigen::VectorXd q, v;
    random_state(*robot, seed, q, v);
    const Eigen::VectorXd qm = robot->mirror_q(q), vm = robot->mirror_v(v);
    const Eigen::MatrixXd M = mb::crba<double>(m, d, q), Mm = mb::crba<double>(m, d, qm);
    const Eigen::VectorXd h = mb::bias<double>(m, d, q, v), hm = mb::bias<double>(m, d, qm, vm);
    const Eigen::MatrixXd Mk = mb::crba<double>(kin, dk, q), Mkm = mb::crba<double>(kin, dk, qm);
    const Eigen::VectorXd hk = mb::bias<double>(kin, dk, q, v), hkm = mb::bias<double>(kin, dk, qm, vm);
    const Eigen::MatrixXd Ms = mb::crba<double>(ms, ds, q);
    const Eigen::VectorXd hs = mb::bias<double>(ms, ds, q, v);
    // the identity
    EXPECT_LT((Mkm - P * Mk * P - 2 * P * (Ms - Mk) * P).norm(), 1e-12 * M.norm()) << "seed " << seed;
    EXPECT_LT((hkm - P * hk - 2 * P * (hs - hk)).norm(), 1e-12 * std::max(1.0, h.norm())) << "seed " << seed;
    // the bound from the inertia changes
    mb::forwardKinematics<double>(ms, ds, q);
    double bound = 0;
    for (int b = 0; b < ms.nbodies(); ++b) {
      const Eigen::Matrix<double, 6, 6> dY = spatial_inertia(ms.bodies[b], ds, b) - spatial_inertia(kin.bodies[b], ds, b);
      if (dY.norm() == 0) continue;
      mb::frameJacobian<double>(ms, ds, ms.frameId(ms.bodies[b].name), J);
      bound += dY.norm() * J.squaredNorm();
    }
    EXPECT_LE((Ms - Mk).norm(), bound * (1 + 1e-9) + 1e-12) << "seed " << seed;
    // the snapped rotations' share, first order in Σ δ: a conservative 2 Σ δ relative (Cassie's
    // reference model shows 0.03 Σ δ)
    EXPECT_LE((M - Mk).norm(), 2 * snapped * M.norm() + 1e-12 * M.norm()) << "seed " << seed;
    EXPECT_LE((Mm - Mkm).norm(), 2 * snapped * M.norm() + 1e-12 * M.norm()) << "seed " << seed;
    // hence the model's mirror error
    const double eM = (Mm - P * M * P).norm();
    EXPECT_LE(eM, 2 * bound + 4 * snapped * M.norm() + 1e-12 * M.norm()) << "seed " << seed;
    worst_M = std::max(worst_M, eM / M.norm());
    worst_h = std::max(worst_h, (hm - P * h).norm() / h.norm());
  }
  RecordProperty("max_relative_mirror_error_M", std::to_string(worst_M));
  RecordProperty("max_relative_mirror_error_h", std::to_string(worst_h));
  std::printf("%s: relative mirror error max over 5 states: M %.3g, h %.3g\n", GetParam().label.c_str(), worst_M, worst_h);
  if (GetParam().exact_mirror) {
    EXPECT_LT(worst_M, 1e-12);
    EXPECT_LT(worst_h, 1e-12);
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
  // symmetric one. Cassie's reference inertial asymmetry moves the CoM a little off centre.
  EXPECT_LT((qm - q).lpNorm<Eigen::Infinity>(), GetParam().exact_mirror ? 1e-8 : 5e-2);
}

INSTANTIATE_TEST_SUITE_P(AllRobots, RobotConformance, ::testing::ValuesIn(instances()),
                         [](const auto& info) { return info.param.label; });

}  // namespace
