// The Envelope-Theorem gradient without a ROM. Its check against central finite differences of
// the re-solved optimal cost (and against the IFT sensitivity) is gradient_check_test.cpp.
#include <gtest/gtest.h>

#include "romopt/modelopt/envelope_gradient.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/nominal_gait.h"

namespace {

using namespace romopt;
using namespace romopt::trajopt;

TEST(EnvelopeGradient, NoRomGivesEmpty) {
  std::shared_ptr<const robot::Robot> robot = plugin::Registry::global().create<robot::Robot>("five_link");
  WalkingOptions options = WalkingOptions::defaults_for(*robot);
  options.knots = 8;
  Task task;
  task.stride_length = 0.25;
  task.duration = 0.4;
  WalkingProblem p(robot, task, options);
  const Eigen::VectorXd x = nominal_gait(p);
  EXPECT_EQ(modelopt::envelope_gradient(p, x, Eigen::VectorXd::Zero(p.num_constraints())).size(), 0);
}

}  // namespace
