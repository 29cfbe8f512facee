// The engine-independent part of romopt::sim::Simulator (input checks, clamping, time) and the
// simulate() helper (control rate, zero-order hold), with a toy simulator: q̈ = B u.
#include <gtest/gtest.h>

#include <cmath>

#include "romopt/common/error.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "toy_simulator.h"
#include "romopt/sim/simulate.h"
#include "romopt/sim/simulator.h"

using romopt::InputError;
using romopt::sim::SimState;
using romopt::sim::Simulator;
using romopt::terrain::Terrain;

namespace {

using romopt::test::ToySimulator;  // q̈ = B u (tests/support/toy_simulator.h)

std::shared_ptr<romopt::robot::Robot> five_link() {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>("five_link");
}

}  // namespace

TEST(SimulatorBase, CallsBeforeLoadAreInputErrors) {
  ToySimulator sim;
  EXPECT_FALSE(sim.loaded());
  EXPECT_THROW(sim.state(), InputError);
  EXPECT_THROW(sim.step(Eigen::VectorXd::Zero(4)), InputError);
  EXPECT_THROW(sim.set_state(Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)), InputError);
  try {
    sim.step(Eigen::VectorXd::Zero(4));
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("load(robot, terrain)"), std::string::npos) << e.what();
  }
}

TEST(SimulatorBase, LoadSetsTheNeutralState) {
  auto robot = five_link();
  ToySimulator sim;
  sim.load(*robot, Terrain::flat());
  EXPECT_EQ(sim.loads, 1);
  EXPECT_EQ(sim.nq(), robot->nq());
  EXPECT_EQ(sim.state().q, robot->spec().neutral_q());
  EXPECT_EQ(sim.state().v, Eigen::VectorXd::Zero(robot->nv()));
  EXPECT_EQ(sim.state().time, 0.0);
  ASSERT_EQ(sim.state().contacts.size(), robot->spec().contact_points().size());
  EXPECT_EQ(sim.state().contacts[0].name, robot->spec().contact_points()[0].name);
}

TEST(SimulatorBase, BadInputsAreInputErrorsNamingTheEntry) {
  auto robot = five_link();
  ToySimulator sim;
  sim.load(*robot, Terrain::flat());
  const Eigen::VectorXd q = robot->spec().neutral_q(), v = Eigen::VectorXd::Zero(7);
  EXPECT_THROW(sim.set_state(Eigen::VectorXd::Zero(6), v), InputError);
  EXPECT_THROW(sim.set_state(q, Eigen::VectorXd::Zero(8)), InputError);
  Eigen::VectorXd bad = q;
  bad[4] = NAN;
  try {
    sim.set_state(bad, v);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("q[4]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(robot->spec().q_names[4]), std::string::npos) << e.what();
  }
  EXPECT_THROW(sim.set_state(q, v, INFINITY), InputError);
  EXPECT_THROW(sim.step(Eigen::VectorXd::Zero(3)), InputError);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(4);
  u[2] = NAN;
  EXPECT_THROW(sim.step(u), InputError);
  Terrain upside_down;
  upside_down.planes[0].normal = -Eigen::Vector3d::UnitZ();
  EXPECT_THROW(sim.load(*robot, upside_down), InputError);
}

TEST(SimulatorBase, InputsAreClampedAndTimeDoesNotDrift) {
  auto robot = five_link();
  ToySimulator sim;
  sim.load(*robot, Terrain::flat());
  sim.set_state(robot->spec().neutral_q(), Eigen::VectorXd::Zero(7), 0.1);
  const Eigen::VectorXd lim = robot->spec().torque_limit;
  Eigen::VectorXd u(4);
  u << 2 * lim[0], -3 * lim[1], 0.5 * lim[2], 0;
  for (int i = 0; i < 1000; ++i) sim.step(u);
  EXPECT_EQ(sim.state().clamped, 2);
  EXPECT_DOUBLE_EQ(sim.state().u[0], lim[0]);
  EXPECT_DOUBLE_EQ(sim.state().u[1], -lim[1]);
  EXPECT_DOUBLE_EQ(sim.state().u[2], 0.5 * lim[2]);
  EXPECT_EQ(sim.state().steps, 1000);
  EXPECT_EQ(sim.state().time, 0.1 + 1000 * 1e-3);
}

TEST(Simulate, CallsTheControllerAtItsRateAndHoldsU) {
  auto robot = five_link();
  ToySimulator sim;
  sim.load(*robot, Terrain::flat());
  std::vector<double> call_times;
  auto controller = [&](const SimState& s) {
    call_times.push_back(s.time);
    return Eigen::VectorXd::Constant(4, static_cast<double>(call_times.size()));
  };
  const auto r = romopt::sim::simulate(sim, controller, 100.0, 0.05);
  EXPECT_EQ(r.steps, 50);
  EXPECT_EQ(r.controller_calls, 5);
  ASSERT_EQ(call_times.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(call_times[k], 0.01 * k, 1e-12);
  ASSERT_EQ(r.t.size(), 51u);  // every step, start and end
  EXPECT_DOUBLE_EQ(r.u[0][0], 1.0);
  EXPECT_DOUBLE_EQ(r.u[9][0], 1.0);   // held
  EXPECT_DOUBLE_EQ(r.u[10][0], 2.0);  // next call at 0.01
  EXPECT_NEAR(sim.state().time, 0.05, 1e-15);

  // a rate that does not divide the simulator's: each call at the first step at or after k/rate
  call_times.clear();
  sim.set_state(robot->spec().neutral_q(), Eigen::VectorXd::Zero(7));
  const auto r2 = romopt::sim::simulate(sim, controller, 300.0, 0.03, {.record_every = 0, .stop = {}, .actuation = {}});
  EXPECT_EQ(r2.controller_calls, 9);
  EXPECT_EQ(r2.t.size(), 2u);
  for (size_t k = 0; k < call_times.size(); ++k) {
    EXPECT_GE(call_times[k], k / 300.0 - 1e-12);
    EXPECT_LT(call_times[k], k / 300.0 + 1e-3);
  }
}

TEST(Simulate, StopsEarlyAndRejectsBadArguments) {
  auto robot = five_link();
  ToySimulator sim;
  sim.load(*robot, Terrain::flat());
  auto zero = [](const SimState&) { return Eigen::VectorXd::Zero(4); };
  romopt::sim::SimulateOptions opt;
  opt.stop = [](const SimState& s) { return s.time >= 0.0105; };
  const auto r = romopt::sim::simulate(sim, zero, 1000.0, 1.0, opt);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.steps, 11);

  EXPECT_THROW(romopt::sim::simulate(sim, zero, 0.0, 1.0), InputError);
  EXPECT_THROW(romopt::sim::simulate(sim, zero, 2000.0, 1.0), InputError);  // faster than the simulator
  EXPECT_THROW(romopt::sim::simulate(sim, zero, 100.0, -1.0), InputError);
  EXPECT_THROW(romopt::sim::simulate(sim, [](const SimState&) { return Eigen::VectorXd::Zero(3); }, 100.0, 0.1),
               InputError);
}
