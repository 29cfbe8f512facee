// Five-link walker checks: the numbers of ../shared/reference/FACTS.md.
#include <gtest/gtest.h>

#include <cmath>

#include "robot_test_util.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"

namespace mb = romopt::multibody;
using romopt::robot::Robot;

namespace {

std::shared_ptr<Robot> five_link() { return romopt::plugin::Registry::global().create<Robot>("five_link"); }

TEST(FiveLink, DimensionsAndMass) {
  const auto r = five_link();
  EXPECT_EQ(r->nq(), 7);
  EXPECT_EQ(r->nv(), 7);
  EXPECT_EQ(r->nu(), 4);
  EXPECT_NEAR(r->model().totalMass(), 20.0, 1e-12);
  EXPECT_EQ(r->spec().base_type, romopt::robot::BaseType::kPlanar);
  EXPECT_EQ(r->spec().contact_points().size(), 2u);
  EXPECT_TRUE(r->spec().loop_closures.empty());
  for (const auto& j : r->spec().joints) {
    if (j.name.find("knee") != std::string::npos) {
      EXPECT_NEAR(j.lower, 5 * M_PI / 180, 1e-12);
      EXPECT_NEAR(j.upper, M_PI / 2, 1e-12);
    } else {
      EXPECT_NEAR(j.lower, -M_PI / 2, 1e-12);
      EXPECT_NEAR(j.upper, M_PI / 2, 1e-12);
    }
  }
}

TEST(FiveLink, GeometryAndInertia) {
  const auto r = five_link();
  const auto& m = r->model();
  mb::Data<double> d(m);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[1] = 1.0;  // hip 1 m up, legs straight down
  mb::forwardKinematics<double>(m, d, q);
  for (const auto& p : r->spec().contact_points())
    EXPECT_LT(mb::pointPosition<double>(m, d, m.frameId(p.frame), p.point).norm(), 1e-15) << p.name;
  // CoM: (10·0.3 + 2·2.5·(−0.25) + 2·2.5·(−0.75)) / 20 above the hip
  EXPECT_NEAR(mb::centerOfMass<double>(m, d).z(), 1.0 + (3.0 - 1.25 - 3.75) / 20.0, 1e-14);
  // pitch inertia about the hip with straight legs: 0.5 + 10·0.09 + 2·2.5·(0.25² + 0.75²)
  const Eigen::MatrixXd M = mb::crba<double>(m, d, q);
  EXPECT_NEAR(M(2, 2), 0.5 + 0.9 + 5.0 * (0.0625 + 0.5625), 1e-12);
  EXPECT_NEAR(M(0, 0), 20.0, 1e-12);
}

TEST(FiveLink, MirrorSwapsLegsWithoutSigns) {
  const auto robot = five_link();
  const auto& s = robot->spec();
  const std::vector<int> expect = {0, 1, 2, 5, 6, 3, 4};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(s.mirror_q.index[i], expect[i]);
    EXPECT_EQ(s.mirror_q.sign[i], 1.0);
    EXPECT_EQ(s.mirror_v.index[i], expect[i]);
  }
}

}  // namespace
