// Model building: dimensions, URDF order, fixed-joint merging, limits, bad input.
#include <gtest/gtest.h>

#include <fstream>

#include "romopt/common/error.h"
#include "romopt_require.h"
#include "test_util.h"

namespace romopt::multibody::test {
namespace {

TEST(MultibodyModel, Dimensions) {
  ModelOptions fixed;
  fixed.base = BaseType::kFixed;
  const Model dp = Model::fromUrdfString(doublePendulum(), fixed);
  EXPECT_EQ(dp.nq, 2);
  EXPECT_EQ(dp.nv, 2);
  EXPECT_EQ(dp.nbodies(), 2);
  EXPECT_DOUBLE_EQ(dp.totalMass(), 1.7);
  EXPECT_DOUBLE_EQ(dp.world_mass, 1.0);
  EXPECT_EQ(dp.joints[1].name, "j2");
  EXPECT_DOUBLE_EQ(dp.joints[1].lower, -2.0);
  EXPECT_DOUBLE_EQ(dp.joints[1].upper, 2.0);
  EXPECT_DOUBLE_EQ(dp.joints[1].effort_limit, 50.0);
  EXPECT_DOUBLE_EQ(dp.joints[1].velocity_limit, 10.0);
  EXPECT_TRUE(std::isinf(dp.joints[0].lower));  // continuous

  const Model fc = Model::fromUrdfString(floatingChain(0.25));
  EXPECT_EQ(fc.nq, 11);
  EXPECT_EQ(fc.nv, 10);
  EXPECT_EQ(fc.nbodies(), 5);  // base, a1, a2 (+sensor), b1, b2
  EXPECT_NEAR(fc.totalMass(), 6.6, 1e-12);
  EXPECT_EQ(fc.joints[0].name, "floating_base");
  EXPECT_EQ(fc.joints[1].name, "ja1");  // file order: ja1, ja2, then jb1, jb2 (depth first)
  EXPECT_EQ(fc.joints[2].name, "ja2");
  EXPECT_EQ(fc.joints[3].name, "jb1");
  EXPECT_EQ(fc.joints[4].name, "jb2");
  EXPECT_DOUBLE_EQ(fc.joints[2].damping, 0.25);
  EXPECT_TRUE(fc.hasFrame("sensor"));
  EXPECT_EQ(fc.frames[fc.frameId("sensor")].body, 2);

  ModelOptions pl;
  pl.base = BaseType::kPlanar;
  const Model fl = Model::fromUrdfString(fiveLink(), pl);
  EXPECT_EQ(fl.nq, 7);
  EXPECT_EQ(fl.nv, 7);
  EXPECT_NEAR(fl.totalMass(), 20.0, 1e-12);
  EXPECT_EQ(fl.joints[0].name, "base_x");
  EXPECT_EQ(fl.joints[2].name, "base_pitch");
  EXPECT_EQ(fl.joints[3].name, "left_hip_pin");
  EXPECT_EQ(fl.joints[5].name, "right_hip_pin");
}

// A Data is copied and moved before any dynamics runs (a problem's per-thread workspaces); its
// Cholesky must then already be a defined factorization, not Eigen's unset state.
TEST(MultibodyData, FreshDataCopiesAndMovesWithADefinedCholesky) {
  for (auto& [name, m] : testModels()) {
    const Data<double> fresh(m);
    Data<double> copied(fresh);
    Data<double> moved(std::move(copied));
    const Eigen::VectorXd b = randomVector(m.nv, 7, 1.0);
    const Data<double>* checked[] = {&fresh, &moved};
    for (const Data<double>* d : checked) {
      ASSERT_EQ(d->llt.info(), Eigen::Success) << name;
      EXPECT_EQ(d->llt.solve(b), b) << name;  // the identity's factor
    }
  }
}

TEST(MultibodyModel, FixedJointMergingPreservesMassAndCom) {
  // The same chain with the fixed joint replaced by a revolute joint at angle 0.
  std::string xml = floatingChain();
  const std::string from = "<joint name=\"jsensor\" type=\"fixed\">";
  const std::string to = "<joint name=\"jsensor\" type=\"continuous\"><axis xyz=\"0 0 1\"/>";
  xml.replace(xml.find(from), from.size(), to);
  const Model merged = Model::fromUrdfString(floatingChain());
  const Model split = Model::fromUrdfString(xml);
  ASSERT_EQ(split.nv, merged.nv + 1);
  EXPECT_NEAR(merged.totalMass(), split.totalMass(), 1e-12);
  const Eigen::VectorXd q = randomConfiguration(merged, 3);
  Eigen::VectorXd qs(split.nq);
  // split order: base(7), ja1, ja2, jsensor, jb1, jb2
  qs << q.head(9), 0.0, q.tail(2);
  Data<double> dm(merged), ds(split);
  forwardKinematics<double>(merged, dm, q);
  forwardKinematics<double>(split, ds, qs);
  EXPECT_LT((centerOfMass(merged, dm) - centerOfMass(split, ds)).norm(), 1e-12);
  // the frame of the merged link sits where the split body is
  const Pose<double> a = framePose(merged, dm, merged.frameId("sensor"));
  const Pose<double> b = framePose(split, ds, split.frameId("sensor"));
  EXPECT_LT((a.p - b.p).norm(), 1e-12);
  EXPECT_LT((a.R - b.R).norm(), 1e-12);
  // mass matrices agree on the common coordinates (sensor joint removed)
  const Eigen::MatrixXd Mm = crba<double>(merged, dm, q);
  const Eigen::MatrixXd Ms = crba<double>(split, ds, qs);
  std::vector<int> idx = {0, 1, 2, 3, 4, 5, 6, 7, 9, 10};
  Eigen::MatrixXd Msub(10, 10);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) Msub(i, j) = Ms(idx[i], idx[j]);
  EXPECT_LT(relErr(Mm, Msub), 1e-12);
}

TEST(MultibodyModel, BadInputNamesFileAndElement) {
  try {
    Model::fromUrdfString("<robot name=\"x\"><link name=\"a\"></robot>", {}, "broken.urdf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.urdf"), std::string::npos) << e.what();
  }
  std::string xml = doublePendulum();
  const std::string lim = "lower=\"-2\" upper=\"2\"";
  xml.replace(xml.find(lim), lim.size(), "lower=\"2\" upper=\"-2\"");
  try {
    Model::fromUrdfString(xml, {}, "limits.urdf");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("limits.urdf"), std::string::npos) << m;
    EXPECT_NE(m.find("j2"), std::string::npos) << m;
    EXPECT_NE(m.find("lower"), std::string::npos) << m;
  }
  const Model dp = Model::fromUrdfString(doublePendulum(), {}, "dp.urdf");
  try {
    dp.frameId("no_such_link", "spec.json:/contacts/0/frame");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no_such_link"), std::string::npos) << m;
    EXPECT_NE(m.find("spec.json:/contacts/0/frame"), std::string::npos) << m;
  }
  EXPECT_THROW(Model::fromUrdfFile("/nonexistent/robot.urdf"), InputError);
  EXPECT_THROW(Model(dp).setArmature("nope", 1.0), InputError);
}

TEST(MultibodyModel, Cassie) {
  if (!haveCassie()) ROMOPT_SKIP_MISSING("the Cassie URDF in plugins/robots/cassie");
  const Model m = Model::fromUrdfFile(cassiePath());
  EXPECT_EQ(m.nq, 19);
  EXPECT_EQ(m.nv, 18);
  EXPECT_NEAR(m.totalMass(), 33.0052, 1e-3);
  Data<double> d(m);
  const Eigen::MatrixXd M = crba<double>(m, d, m.neutral());
  // FACTS.md: Pinocchio's diag(M) at neutral (no rotor inertia; URDF armature none)
  Eigen::VectorXd ref(18);
  ref << 33.0052, 33.0052, 33.0052, 3.68692, 3.23476, 0.781029, 1.53571, 0.0395902, 1.13811,
      0.768042, 0.115676, 0.00131458, 1.53573, 0.0396089, 1.13811, 0.768042, 0.115676,
      0.00131458;
  for (int i = 0; i < 18; ++i) EXPECT_NEAR(M(i, i), ref(i), 2e-4 * std::max(1.0, ref(i))) << i;
}

}  // namespace
}  // namespace romopt::multibody::test
