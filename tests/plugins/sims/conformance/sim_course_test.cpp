// Every simulator plugin's ground for a course of tiles (terrain.h regions): Cassie stands with
// each foot on its own raised tile (the seam between them under the pelvis) exactly as on a plane
// of the same height; on a sloped tile its contacts sit at the tile's height and push along its
// normal; a point beyond every tile finds no ground.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "romopt/sim/simulate.h"
#include "conformance_simulators.h"
#include "sim_test_util.h"

using romopt::sim::SimState;
using romopt::terrain::Terrain;
using namespace romopt::sim::testing;

namespace {

class SimCourse : public ::testing::TestWithParam<std::string> {};

Terrain raised_course(double h) {
  Terrain t;
  t.planes.clear();
  // split at y = 0: the left foot on one tile, the right foot on the other
  t.planes.push_back({Eigen::Vector3d(0, 0, h), Eigen::Vector3d::UnitZ(), {{-1, 0}, {1, 0}, {1, 1}, {-1, 1}}});
  t.planes.push_back({Eigen::Vector3d(0, 0, h), Eigen::Vector3d::UnitZ(), {{-1, -1}, {1, -1}, {1, 0}, {-1, 0}}});
  t.validate();
  return t;
}

/// Cassie in `engine` on `terrain`, started at its standing pose moved by (dx, 0, dz) and held
/// there `seconds` by a PD around that pose; returns the simulator at the end.
std::shared_ptr<romopt::sim::Simulator> hold_standing(const std::string& engine, const Terrain& terrain, double dx,
                                                      double dz, double seconds) {
  auto robot = make_robot("cassie");
  auto sim = make_sim(engine);
  sim->load(*robot, terrain);
  Eigen::VectorXd q0 = robot->standing_pose();
  q0[0] += dx;
  q0[2] += dz;
  sim->set_state(q0, Eigen::VectorXd::Zero(robot->nv()));
  StandingController pd(*robot, q0, 1000.0, 40.0);
  romopt::sim::SimulateOptions opt;
  opt.record_every = 0;
  romopt::sim::simulate(*sim, [&](const SimState& s) { return pd(s); }, 1.0 / sim->time_step(), seconds, opt);
  return sim;
}

/// Stands 1.5 s with a PD hold; returns the final pelvis height above `h` and the final normal force total.
std::pair<double, double> stand_on(const std::string& engine, const Terrain& terrain, double h) {
  const auto sim = hold_standing(engine, terrain, 0.0, h, 1.5);
  double fz = 0;
  for (const auto& c : sim->state().contacts) {
    fz += c.force.z();
    if (c.in_contact) {
      EXPECT_NEAR(c.position.z(), h, 2e-3) << c.name;
    }
  }
  return {sim->state().q[2] - h, fz};
}
}  // namespace

TEST_P(SimCourse, StandsOnTwoTilesAsOnAPlane) {
  const auto plane = stand_on(GetParam(), Terrain::flat(0.3), 0.3);
  const auto tiles = stand_on(GetParam(), raised_course(0.3), 0.3);
  std::printf("pelvis above the ground: plane %.5f m, tiles %.5f m; normal force %.1f / %.1f N\n", plane.first,
              tiles.first, plane.second, tiles.second);
  EXPECT_NEAR(tiles.first, plane.first, 2e-3);
  EXPECT_NEAR(tiles.second, plane.second, 0.02 * plane.second);
  EXPECT_GT(tiles.second, 200.0);  // the robot's weight is carried
}

TEST_P(SimCourse, ContactsSitOnASlopedTile) {
  // flat for x < 0, rising 0.1 rad for x > 0 (they meet at x = 0); Cassie stands on the slope
  Terrain t;
  t.planes.clear();
  const double a = 0.1;
  t.planes.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), {{-2, -1}, {0, -1}, {0, 1}, {-2, 1}}});
  t.planes.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d(-std::sin(a), 0, std::cos(a)), {{0, -1}, {2, -1}, {2, 1}, {0, 1}}});
  t.validate();
  const auto sim = hold_standing(GetParam(), t, 0.5, t.height(0.5, 0.0) + 0.01, 0.5);
  int touching = 0;
  for (const auto& c : sim->state().contacts)
    if (c.in_contact) {
      ++touching;
      EXPECT_GT(c.position.x(), 0.0) << c.name;
      EXPECT_NEAR(c.position.z(), t.height(c.position.x(), c.position.y()), 3e-3) << c.name;
      EXPECT_GT(c.force.dot(t.normal(c.position.x(), c.position.y())), 0.0) << c.name;
    }
  EXPECT_GE(touching, 2);
}

TEST_P(SimCourse, NoGroundBeyondTheTiles) {
  auto robot = make_robot("cassie");
  auto sim = make_sim(GetParam());
  sim->load(*robot, raised_course(0.0));
  Eigen::VectorXd q0 = robot->standing_pose();
  q0[0] = 3.0;  // beyond the tiles: falls through
  sim->set_state(q0, Eigen::VectorXd::Zero(robot->nv()));
  for (int i = 0; i < 400; ++i) sim->step(Eigen::VectorXd::Zero(robot->nu()));
  EXPECT_LT(sim->state().q[2], q0[2] - 0.1);
  for (const auto& c : sim->state().contacts) EXPECT_FALSE(c.in_contact) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Sims, SimCourse, ::testing::ValuesIn(available_simulators()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SimCourse);
