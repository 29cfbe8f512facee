// Conformance suite over every simulator plugin × robot plugin: input checks, state round trip,
// time, clamping, determinism, free fall (no contact forces, the centre of mass falls at g), an
// external force's impulse and a standing robot whose weight the contacts carry.
#include <gtest/gtest.h>

#include <random>

#include "romopt/common/error.h"
#include "romopt/sim/simulate.h"
#include "conformance_simulators.h"
#include "sim_test_util.h"

using romopt::InputError;
using romopt::sim::SimState;
using romopt::sim::Simulator;
using romopt::terrain::Terrain;
using namespace romopt::sim::testing;

namespace {

const std::vector<std::string> kRobots = {"cassie", "five_link"};

struct Param {
  std::string sim, robot;
};
void PrintTo(const Param& p, std::ostream* os) { *os << p.sim << " / " << p.robot; }
std::string name(const ::testing::TestParamInfo<Param>& p) { return p.param.sim + "_" + p.param.robot; }
std::vector<Param> params() {
  std::vector<Param> ps;
  for (const auto& s : available_simulators())
    for (const auto& r : kRobots) ps.push_back({s, r});
  return ps;
}

class SimConformance : public ::testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    robot = make_robot(GetParam().robot);
    sim = make_sim(GetParam().sim);
    stand = robot->standing_pose();
  }
  std::shared_ptr<romopt::robot::Robot> robot;
  std::shared_ptr<Simulator> sim;
  Eigen::VectorXd stand;
};

}  // namespace

TEST(SimRegistry, EveryPluginIsCovered) {
  const auto names = romopt::plugin::Registry::global().names(Simulator::kKind);
  for (const auto& n : names)
    EXPECT_NE(std::find(kSimulators.begin(), kSimulators.end(), n), kSimulators.end())
        << "simulator plugin '" << n << "' is not in the conformance suite";
}

TEST_P(SimConformance, CallsBeforeLoadAndBadInputsAreInputErrors) {
  EXPECT_FALSE(sim->loaded());
  EXPECT_THROW(sim->state(), InputError);
  EXPECT_THROW(sim->step(Eigen::VectorXd::Zero(robot->nu())), InputError);
  sim->load(*robot, Terrain::flat());
  ASSERT_TRUE(sim->loaded());
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(robot->nv());
  EXPECT_THROW(sim->set_state(stand.head(robot->nq() - 1), v), InputError);
  EXPECT_THROW(sim->set_state(stand, Eigen::VectorXd::Zero(robot->nv() + 1)), InputError);
  Eigen::VectorXd q = stand;
  q[robot->nq() - 1] = NAN;
  EXPECT_THROW(sim->set_state(q, v), InputError);
  if (robot->spec().base_type == romopt::robot::BaseType::kFloating) {
    q = stand;
    q.segment<4>(3).setZero();
    EXPECT_THROW(sim->set_state(q, v), InputError);
  }
  EXPECT_THROW(sim->step(Eigen::VectorXd::Zero(robot->nu() + 2)), InputError);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(robot->nu());
  u[0] = INFINITY;
  EXPECT_THROW(sim->step(u), InputError);
  // the failed calls changed nothing
  sim->set_state(stand, v);
  EXPECT_EQ(sim->state().q, stand);
}

TEST_P(SimConformance, StateRoundTripTimeAndClamping) {
  sim->load(*robot, Terrain::flat());
  Eigen::VectorXd q = stand;
  q[q.size() - 1] += 0.01;
  if (robot->spec().base_type == romopt::robot::BaseType::kFloating) {
    q[2] += 0.5;
    q.segment<4>(3) *= 2.0;  // normalized by set_state
  }
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(robot->nv(), -0.3, 0.3);
  sim->set_state(q, v, 2.5);
  if (robot->spec().base_type == romopt::robot::BaseType::kFloating) q.segment<4>(3).normalize();
  EXPECT_LT((sim->state().q - q).norm(), 1e-12);
  EXPECT_LT((sim->state().v - v).norm(), 1e-12);
  EXPECT_EQ(sim->state().time, 2.5);
  const Eigen::VectorXd u = 10.0 * robot->spec().torque_limit;
  for (int i = 0; i < 10; ++i) sim->step(u);
  EXPECT_EQ(sim->state().time, 2.5 + 10 * sim->time_step());
  EXPECT_EQ(sim->state().clamped, robot->nu());
  EXPECT_EQ(sim->state().u, robot->spec().torque_limit);
  EXPECT_TRUE(sim->state().q.allFinite());
}

TEST_P(SimConformance, DeterministicBitForBit) {
  auto run = [&](Simulator& s, bool load) {
    if (load) s.load(*robot, Terrain::incline(0.05));
    Eigen::VectorXd q = stand;
    s.set_state(q, Eigen::VectorXd::Zero(robot->nv()));
    StandingController pd(*robot, stand, 100.0, 5.0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> noise(-5.0, 5.0);
    for (int i = 0; i < 400; ++i) {
      Eigen::VectorXd u = pd(s.state());
      for (int k = 0; k < u.size(); ++k) u[k] += noise(rng);
      s.step(u);
    }
    return s.state();
  };
  auto other = make_sim(GetParam().sim);
  const SimState a = run(*sim, true), b = run(*other, true);
  EXPECT_EQ(a.q, b.q);  // exact
  EXPECT_EQ(a.v, b.v);
  for (size_t i = 0; i < a.contacts.size(); ++i) EXPECT_EQ(a.contacts[i].force, b.contacts[i].force);
  // and the same simulator again after set_state (nothing left over from the first run)
  const SimState c = run(*sim, false);
  EXPECT_EQ(a.q, c.q);
  EXPECT_EQ(a.v, c.v);
}

TEST_P(SimConformance, FreeFallHasNoContactForcesAndTheCentreOfMassFallsAtG) {
  sim->load(*robot, Terrain::flat());
  Eigen::VectorXd q = stand;
  if (robot->spec().base_type == romopt::robot::BaseType::kFloating)
    q[2] += 2.0;
  else
    q[1] += 2.0;
  sim->set_state(q, Eigen::VectorXd::Zero(robot->nv()));
  const int n = static_cast<int>(0.1 / sim->time_step());
  for (int i = 0; i < n; ++i) sim->step(Eigen::VectorXd::Zero(robot->nu()));
  const double t = sim->state().time;
  const Eigen::Vector3d vc = com_velocity(*robot, sim->state().q, sim->state().v);
  const double g = robot->model().gravity.norm();
  EXPECT_NEAR(vc.z(), -g * t, 1e-3 * g * t);
  EXPECT_NEAR(vc.x(), 0.0, 1e-3 * g * t);
  EXPECT_NEAR(vc.y(), 0.0, 1e-3 * g * t);
  for (const auto& c : sim->state().contacts) {
    EXPECT_FALSE(c.in_contact) << c.name;
    EXPECT_EQ(c.force.norm(), 0.0) << c.name;
  }
}

TEST_P(SimConformance, AnExternalForceChangesTheMomentumByItsImpulseUntilCleared) {
  sim->load(*robot, Terrain::flat());
  Eigen::VectorXd q = stand;
  q[robot->spec().base_type == romopt::robot::BaseType::kFloating ? 2 : 1] += 2.0;  // in the air
  sim->set_state(q, Eigen::VectorXd::Zero(robot->nv()));
  const auto& bodies = robot->model().bodies;
  int body = 0;  // the heaviest: the pelvis or the torso, away from the system's centre of mass
  for (int b = 0; b < static_cast<int>(bodies.size()); ++b)
    if (bodies[b].mass > bodies[body].mass) body = b;
  const double m = robot->model().totalMass(), g = robot->model().gravity.norm();
  const Eigen::Vector3d force(0.5 * m * g, 0.0, 0.0);  // along x: in the plane of a planar robot too

  EXPECT_THROW(sim->set_external_force(static_cast<int>(bodies.size()), force), InputError);
  EXPECT_THROW(sim->set_external_force(-1, force), InputError);
  EXPECT_THROW(sim->set_external_force(body, Eigen::Vector3d(NAN, 0, 0)), InputError);
  for (int b = 0; b < static_cast<int>(bodies.size()); ++b)  // a planar base's virtual bodies
    if (!(bodies[b].mass > 0)) {
      EXPECT_THROW(sim->set_external_force(b, force), InputError) << bodies[b].name;
    }
  EXPECT_TRUE(sim->external_forces().empty());
  sim->set_external_force(body, 2.0 * force);
  sim->set_external_force(body, force);  // replaces
  ASSERT_EQ(sim->external_forces().size(), 1u);
  EXPECT_EQ(sim->external_forces()[0].force, force);

  const int n = static_cast<int>(0.1 / sim->time_step());
  for (int i = 0; i < n; ++i) sim->step(Eigen::VectorXd::Zero(robot->nu()));
  const double t = sim->state().time;
  Eigen::Vector3d vc = com_velocity(*robot, sim->state().q, sim->state().v);
  // the horizontal momentum gains the impulse; gravity alone acts vertically
  EXPECT_NEAR(m * vc.x(), force.x() * t, 1e-3 * force.x() * t);
  EXPECT_NEAR(vc.z(), -g * t, 1e-3 * g * t);
  EXPECT_NEAR(vc.y(), 0.0, 1e-3 * g * t);

  sim->set_external_force(body, Eigen::Vector3d::Zero());  // removes it
  EXPECT_TRUE(sim->external_forces().empty());
  for (int i = 0; i < n; ++i) sim->step(Eigen::VectorXd::Zero(robot->nu()));
  vc = com_velocity(*robot, sim->state().q, sim->state().v);
  EXPECT_NEAR(m * vc.x(), force.x() * t, 1e-3 * force.x() * t);

  sim->set_external_force(body, force);
  sim->set_state(q, Eigen::VectorXd::Zero(robot->nv()));
  EXPECT_EQ(sim->external_forces().size(), 1u);  // kept across set_state
  sim->clear_external_forces();
  EXPECT_TRUE(sim->external_forces().empty());
  sim->set_external_force(body, force);
  sim->load(*robot, Terrain::flat());
  EXPECT_TRUE(sim->external_forces().empty());  // cleared by load
}

TEST_P(SimConformance, StandingRobotsWeightIsCarriedByTheContacts) {
  sim->load(*robot, Terrain::flat());
  sim->set_state(stand, Eigen::VectorXd::Zero(robot->nv()));
  StandingController pd(*robot, stand, 1000.0, 20.0);  // stiff enough to be stable (docs/sims.md)
  const auto r = romopt::sim::simulate(*sim, [&](const SimState& s) { return pd(s); }, 1.0 / sim->time_step(), 1.0,
                                       {.record_every = 0, .stop = {}, .actuation = {}});
  EXPECT_EQ(r.steps, static_cast<long>(std::lround(1.0 / sim->time_step())));
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (const auto& c : sim->state().contacts) {
    EXPECT_TRUE(c.in_contact) << c.name;
    EXPECT_NEAR(c.position.z(), 0.0, 2e-3) << c.name;
    total += c.force;
  }
  const double weight = robot->model().totalMass() * robot->model().gravity.norm();
  EXPECT_NEAR(total.z(), weight, 0.02 * weight);
  EXPECT_LT(total.head<2>().norm(), 0.02 * weight);
  EXPECT_LT((base_position(*robot, sim->state().q) - base_position(*robot, stand)).norm(), 0.01);
}

INSTANTIATE_TEST_SUITE_P(Sims, SimConformance, ::testing::ValuesIn(params()), name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SimConformance);
