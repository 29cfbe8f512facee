// M(q) and h(q, v) of the project's multibody library against DART 6.12, an independent engine
// loading the same URDF files, on random states: agreement to 1e-8 relative. Likewise the
// constraints the trajectory optimization and the controllers use (multibody/constraints.h):
// each contact point's position, Jacobian and J̇v, and each loop closure's residual
// ‖p_a − p_b‖ − d, Jacobian and J̇v, with the points and distances of the robots' spec files,
// built from DART's point positions, Jacobians and Jacobian derivatives.
//
// Conventions mapped: DART's FreeJoint velocity is the pelvis spatial velocity in the pelvis frame
// ordered [angular; linear]; ours is [linear; angular] in the same frame (a permutation). DART's
// PlanarJoint in the XZ plane turns about −y (ours about +y): a sign. Damping and armature are
// not part of DART's getCoriolisAndGravityForces/getMassMatrix, so the comparison uses the bare
// URDF model; ModelCarriesArmatureAndDamping (conformance suite) covers those terms.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "romopt/multibody/constraints.h"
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

Eigen::Vector3d vec3(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

struct DartPoint {
  Eigen::Vector3d p, jdotv;
  Eigen::MatrixXd J;  ///< 3 × nv in our velocity coordinates
};

/// A point fixed in `link`, from DART (after setPositions/setVelocities).
DartPoint dart_point(const DartRobot& d, const std::string& link, const Eigen::Vector3d& point, const Eigen::VectorXd& vd) {
  const auto* bn = d.skel->getBodyNode(link);
  EXPECT_NE(bn, nullptr) << link;
  DartPoint r;
  r.p = bn->getWorldTransform() * point;
  const Eigen::MatrixXd Jd = d.skel->getLinearJacobian(bn, point);
  r.J = Jd * d.P.transpose();  // v_dart = Pᵀ v
  r.jdotv = d.skel->getLinearJacobianDeriv(bn, point) * vd;
  return r;
}

void cross_check_constraints(const std::string& robot, mb::BaseType base) {
  mb::ModelOptions opt;
  opt.base = base;
  opt.read_damping = false;
  const mb::Model model = mb::Model::fromUrdfFile(urdf_path(robot), opt);
  DartRobot d = load_dart(robot, model);
  ASSERT_TRUE(d.skel) << "DART could not load " << urdf_path(robot);
  const nlohmann::json spec =
      nlohmann::json::parse(std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/plugins/robots/" + robot + "/" + robot + ".spec.json"));
  // every contact point (3 rows each) and every loop closure, as the robot's constraint sets hold them
  struct Point {
    std::string link;
    Eigen::Vector3d point;
  };
  std::vector<Point> points;
  mb::ConstraintSet set;
  for (const auto& f : spec.at("feet"))
    for (const auto& p : f.at("points")) {
      points.push_back({f.at("frame").get<std::string>(), vec3(p.at("point"))});
      set.contacts.push_back({model.frameId(points.back().link), points.back().point, {true, true, true},
                              Eigen::Vector3d(0.1, -0.2, 0.3)});
    }
  struct Closure {
    Point a, b;
    double distance;
  };
  std::vector<Closure> closures;
  for (const auto& c : spec.value("loop_closures", nlohmann::json::array())) {
    closures.push_back({{c.at("frame_a").get<std::string>(), vec3(c.at("point_a"))},
                        {c.at("frame_b").get<std::string>(), vec3(c.at("point_b"))},
                        c.at("distance").get<double>()});
    const Closure& k = closures.back();
    set.distances.push_back({model.frameId(k.a.link), k.a.point, model.frameId(k.b.link), k.b.point, k.distance});
  }
  ASSERT_GE(points.size(), 2u);
  if (robot == "cassie") {
    ASSERT_EQ(closures.size(), 2u);
  }
  mb::Data<double> data(model);
  mb::ConstraintData<double> cd(model, set);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  double worst_p = 0, worst_J = 0, worst_a = 0, worst_phi = 0, worst_Jl = 0, worst_al = 0;
  double largest_jdotv = 0;  // the velocity terms compared are not all zero
  for (unsigned seed = 0; seed < 20; ++seed) {
    const Eigen::VectorXd q = mb::randomConfiguration(model, 100 + seed);
    Eigen::VectorXd v(model.nv);
    for (int i = 0; i < model.nv; ++i) v[i] = u(rng);
    Eigen::VectorXd qd, vd;
    to_dart(model, d, q, v, qd, vd);
    d.skel->setPositions(qd);
    d.skel->setVelocities(vd);
    mb::computeConstraints<double>(model, data, set, cd, q, v);
    ASSERT_EQ(cd.m, 3 * static_cast<int>(points.size()) + static_cast<int>(closures.size()));
    for (size_t k = 0; k < points.size(); ++k) {
      const DartPoint r = dart_point(d, points[k].link, points[k].point, vd);
      const int row = 3 * static_cast<int>(k);
      const Eigen::Vector3d phi = cd.phi.segment<3>(row), jdotv = cd.Jdotv.segment<3>(row);
      const Eigen::MatrixXd J = cd.J.middleRows(row, 3);
      const double ep = (phi - (r.p - set.contacts[k].anchor)).norm() / (1 + r.p.norm());
      const double eJ = rel(J, r.J), ea = (jdotv - r.jdotv).norm() / (1 + r.jdotv.norm());
      EXPECT_LT(ep, 1e-10) << robot << " point " << k << " seed " << seed;
      EXPECT_LT(eJ, 1e-10) << robot << " point " << k << " seed " << seed;
      EXPECT_LT(ea, 1e-8) << robot << " point " << k << " seed " << seed << ": " << jdotv.transpose() << " against "
                          << r.jdotv.transpose();
      // the point functions themselves (what the controllers call)
      mb::forwardKinematics<double>(model, data, q, v);
      const int frame = model.frameId(points[k].link);
      EXPECT_LT((mb::pointPosition<double>(model, data, frame, points[k].point) - r.p).norm(), 1e-10 * (1 + r.p.norm()));
      EXPECT_LT((mb::pointJdotV<double>(model, data, frame, points[k].point) - r.jdotv).norm(), 1e-8 * (1 + r.jdotv.norm()));
      worst_p = std::max(worst_p, ep), worst_J = std::max(worst_J, eJ), worst_a = std::max(worst_a, ea);
      largest_jdotv = std::max(largest_jdotv, r.jdotv.norm());
    }
    for (size_t k = 0; k < closures.size(); ++k) {
      const DartPoint a = dart_point(d, closures[k].a.link, closures[k].a.point, vd);
      const DartPoint b = dart_point(d, closures[k].b.link, closures[k].b.point, vd);
      // φ = ‖r‖ − d, J = r̂ᵀ (J_a − J_b), J̇v = r̂ · (J̇v_a − J̇v_b) + (‖ṙ‖² − (r̂ · ṙ)²) / ‖r‖
      const Eigen::Vector3d r = a.p - b.p, rdot = (a.J - b.J) * v, n = r.normalized();
      const double phi = r.norm() - closures[k].distance;
      const Eigen::RowVectorXd J = n.transpose() * (a.J - b.J);
      const double jdotv = n.dot(a.jdotv - b.jdotv) + (rdot.squaredNorm() - n.dot(rdot) * n.dot(rdot)) / r.norm();
      const int row = 3 * static_cast<int>(points.size()) + static_cast<int>(k);
      const double ephi = std::abs(cd.phi[row] - phi), eJ = rel(cd.J.row(row), J);
      const double ea = std::abs(cd.Jdotv[row] - jdotv) / (1 + std::abs(jdotv));
      EXPECT_LT(ephi, 1e-10) << robot << " closure " << k << " seed " << seed;
      EXPECT_LT(eJ, 1e-10) << robot << " closure " << k << " seed " << seed;
      EXPECT_LT(ea, 1e-8) << robot << " closure " << k << " seed " << seed << ": " << cd.Jdotv[row] << " against " << jdotv;
      worst_phi = std::max(worst_phi, ephi), worst_Jl = std::max(worst_Jl, eJ), worst_al = std::max(worst_al, ea);
    }
  }
  EXPECT_GT(largest_jdotv, 1.0) << robot;
  std::printf("%s constraints vs DART over 20 random states: contact points p %.1e, J %.1e, Jdot v %.1e; loop closures "
              "phi %.1e, J %.1e, Jdot v %.1e\n",
              robot.c_str(), worst_p, worst_J, worst_a, worst_phi, worst_Jl, worst_al);
}

#endif

TEST(CrossEngine, CassieContactPointsAndLoopClosuresAgreeWithDart) {
#if ROMOPT_HAVE_DART
  cross_check_constraints("cassie", mb::BaseType::kFloating);
#else
  ROMOPT_SKIP_MISSING("DART (apt-get install libdart-dev libdart-utils-urdf-dev)") << "cross-check skipped";
#endif
}

TEST(CrossEngine, FiveLinkContactPointsAgreeWithDart) {
#if ROMOPT_HAVE_DART
  cross_check_constraints("five_link", mb::BaseType::kPlanar);
#else
  ROMOPT_SKIP_MISSING("DART (apt-get install libdart-dev libdart-utils-urdf-dev)") << "cross-check skipped";
#endif
}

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
