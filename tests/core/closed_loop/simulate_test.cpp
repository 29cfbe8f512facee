// closed_loop::simulate: a simulator under a controller plugin, called every period() with u held,
// with a toy simulator (q̈ = B u) and a controller that counts its calls.
#include <gtest/gtest.h>

#include <limits>

#include "romopt/closed_loop/simulate.h"
#include "romopt/common/error.h"
#include "romopt/plugin/registry.h"
#include "romopt/robot/robot.h"
#include "toy_simulator.h"

using romopt::InputError;
using romopt::sim::SimState;
using romopt::terrain::Terrain;

namespace {

using romopt::test::ToySimulator;  // q̈ = B u (tests/support/toy_simulator.h)

class CountingController : public romopt::control::Controller {
 public:
  explicit CountingController(double period) : period_(period) {}
  double period() const override { return period_; }
  void start(const romopt::control::ControllerSetup&) override {}
  romopt::control::CommandCheck set_command(const romopt::control::WalkingCommand& c) override { return {c, {}}; }
  void compute(double, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
               Eigen::Ref<Eigen::VectorXd> u) override {
    u.setConstant(1.0);
    ++calls;
  }
  int calls = 0;

 private:
  double period_;
};

std::shared_ptr<romopt::robot::Robot> five_link() {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>("five_link");
}

}  // namespace

TEST(ClosedLoopSimulate, CallsTheControllerEveryPeriod) {
  auto robot = five_link();
  ToySimulator sim;
  sim.load(*robot, Terrain::flat());
  CountingController c(0.01);
  const auto r = romopt::closed_loop::simulate(sim, c, 0.1);
  EXPECT_EQ(c.calls, 10);
  EXPECT_EQ(r.controller_calls, 10);
  EXPECT_EQ(r.steps, 100);
  EXPECT_DOUBLE_EQ(sim.state().u[0], 1.0);
}

TEST(ClosedLoopSimulate, RejectsAPeriodThatIsNotPositive) {
  auto robot = five_link();
  ToySimulator sim;
  sim.load(*robot, Terrain::flat());
  for (double p : {0.0, -0.01, std::numeric_limits<double>::quiet_NaN()}) {
    CountingController c(p);
    EXPECT_THROW(romopt::closed_loop::simulate(sim, c, 0.1), InputError) << p;
    EXPECT_EQ(c.calls, 0);
  }
}
