// M(q) and h(q, v) of the project's multibody library against DART 6.12, an independent engine
// loading the same URDF files, on random states: agreement to 1e-8 relative.
//
// Conventions mapped: DART's FreeJoint velocity is the pelvis spatial velocity in the pelvis frame
// ordered [angular; linear]; ours is [linear; angular] in the same frame (a permutation). DART's
// PlanarJoint in the XZ plane turns about −y (ours about +y): a sign. Damping and armature are
// not part of DART's getCoriolisAndGravityForces/getMassMatrix, so the comparison uses the bare
// URDF model; ModelCarriesArmatureAndDamping (conformance suite) covers those terms.
#include <gtest/gtest.h>

#include <random>

#include "romopt/multibody/multibody.h"
#include "romopt_require.h"

#if ROMOPT_HAVE_DART
#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/FreeJoint.hpp>
#include <dart/dynamics/PlanarJoint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/utils/urdf/DartLoader.hpp>
#endif

namespace mb = romopt::multibody;

namespace {

std::string urdf_path(const std::string& robot) {
  return std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/" + robot + "/" + robot + ".urdf";
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

#if ROMOPT_HAVE_DART

struct DartRobot {
  dart::dynamics::SkeletonPtr skel;
  Eigen::MatrixXd P;  ///< ours = P · dart (velocity coordinates)
};

DartRobot load_dart(const std::string& robot, const mb::Model& model) {
  dart::utils::DartLoader loader;
  DartRobot d;
  d.skel = loader.parseSkeleton(dart::common::Uri::createFromPath(urdf_path(robot)));
  if (!d.skel) return d;
  d.skel->setGravity(model.gravity);
  if (model.base == mb::BaseType::kPlanar) {
    auto* j = d.skel->getRootBodyNode()->changeParentJointType<dart::dynamics::PlanarJoint>();
    j->setArbitraryPlane(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());  // turns about x × z = −y
  }
  const int nv = model.nv;
  d.P = Eigen::MatrixXd::Zero(nv, nv);
  if (model.base == mb::BaseType::kFloating) {
    for (int k = 0; k < 3; ++k) {
      d.P(k, 3 + k) = 1.0;  // our linear = DART's entries 3..5
      d.P(3 + k, k) = 1.0;  // our angular = DART's entries 0..2
    }
  } else if (model.base == mb::BaseType::kPlanar) {
    d.P(0, 0) = 1.0;
    d.P(1, 1) = 1.0;
    d.P(2, 2) = -1.0;  // DART turns about −y
  }
  for (const auto& j : model.joints) {
    if (j.nv != 1 || j.urdf_type.rfind("planar", 0) == 0) continue;
    const auto* dj = d.skel->getJoint(j.name);
    if (!dj) return {};
    d.P(j.idx_v, static_cast<int>(dj->getIndexInSkeleton(0))) = 1.0;
  }
  return d;
}

/// DART's positions and velocities for our (q, v).
void to_dart(const mb::Model& model, const DartRobot& d, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
             Eigen::VectorXd& qd, Eigen::VectorXd& vd) {
  vd = d.P.transpose() * v;
  qd = Eigen::VectorXd::Zero(d.skel->getNumDofs());
  if (model.base == mb::BaseType::kFloating) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix();
    T.translation() = q.head<3>();
    qd.head<6>() = dart::dynamics::FreeJoint::convertToPositions(T);
  } else if (model.base == mb::BaseType::kPlanar) {
    qd[0] = q[0];
    qd[1] = q[1];
    qd[2] = -q[2];
  }
  for (const auto& j : model.joints) {
    if (j.nv != 1 || j.urdf_type.rfind("planar", 0) == 0) continue;
    qd[d.skel->getJoint(j.name)->getIndexInSkeleton(0)] = q[j.idx_q];
  }
}

void cross_check(const std::string& robot, mb::BaseType base) {
  mb::ModelOptions opt;
  opt.base = base;
  opt.read_damping = false;  // DART's bias has no damping; the bare URDF model
  const mb::Model model = mb::Model::fromUrdfFile(urdf_path(robot), opt);
  DartRobot d = load_dart(robot, model);
  ASSERT_TRUE(d.skel) << "DART could not load " << urdf_path(robot);
  ASSERT_EQ(static_cast<int>(d.skel->getNumDofs()), model.nv);
  EXPECT_NEAR(d.skel->getMass(), model.totalMass(), 1e-12);
  mb::Data<double> data(model);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  double worst_M = 0, worst_h = 0;
  for (unsigned seed = 0; seed < 20; ++seed) {
    const Eigen::VectorXd q = mb::randomConfiguration(model, seed);
    Eigen::VectorXd v(model.nv);
    for (int i = 0; i < model.nv; ++i) v[i] = u(rng);
    Eigen::VectorXd qd, vd;
    to_dart(model, d, q, v, qd, vd);
    d.skel->setPositions(qd);
    d.skel->setVelocities(vd);
    const Eigen::MatrixXd Md = d.P * d.skel->getMassMatrix() * d.P.transpose();
    const Eigen::VectorXd hd = d.P * d.skel->getCoriolisAndGravityForces();
    const Eigen::MatrixXd M = mb::crba<double>(model, data, q);
    const Eigen::VectorXd h = mb::bias<double>(model, data, q, v);
    worst_M = std::max(worst_M, rel(M, Md));
    worst_h = std::max(worst_h, rel(h, hd));
    EXPECT_LT(rel(M, Md), 1e-8) << robot << " seed " << seed;
    EXPECT_LT(rel(h, hd), 1e-8) << robot << " seed " << seed;
    // gravity alone (v = 0) too
    d.skel->setVelocities(Eigen::VectorXd::Zero(model.nv));
    const Eigen::VectorXd gd = d.P * d.skel->getGravityForces();
    EXPECT_LT(rel(mb::gravity<double>(model, data, q), gd), 1e-8) << robot << " seed " << seed;
  }
  ::testing::Test::RecordProperty("worst_rel_M", std::to_string(worst_M));
  ::testing::Test::RecordProperty("worst_rel_h", std::to_string(worst_h));
  std::printf("%s vs DART over 20 random states: max rel. error M %.2e, h %.2e\n", robot.c_str(), worst_M, worst_h);
}

#endif

TEST(CrossEngine, CassieMassMatrixAndBiasAgreeWithDart) {
#if ROMOPT_HAVE_DART
  cross_check("cassie", mb::BaseType::kFloating);
#else
  ROMOPT_SKIP_MISSING("DART (apt-get install libdart-dev libdart-utils-urdf-dev)") << "cross-check skipped";
#endif
}

TEST(CrossEngine, FiveLinkMassMatrixAndBiasAgreeWithDart) {
#if ROMOPT_HAVE_DART
  cross_check("five_link", mb::BaseType::kPlanar);
#else
  ROMOPT_SKIP_MISSING("DART (apt-get install libdart-dev libdart-utils-urdf-dev)") << "cross-check skipped";
#endif
}

}  // namespace
