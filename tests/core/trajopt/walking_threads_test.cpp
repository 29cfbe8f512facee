// Threaded evaluation inside one solve (WalkingOptions::threads): constraints, Jacobian and
// Hessian bit-identical to the single-threaded path, on both robots with the LIP embedded (R2:
// every block kind); the analytical CoM derivatives against the AD reference; the option's JSON.
#include <gtest/gtest.h>

#include <random>

#include "romopt/common/error.h"
#include "romopt/multibody/derivatives.h"
#include "romopt/multibody/multibody.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_problem.h"

namespace {

using namespace romopt;
using namespace romopt::trajopt;

class WalkingThreadsTest : public ::testing::TestWithParam<std::string> {};

TEST_P(WalkingThreadsTest, EveryThreadCountGivesBitIdenticalValues) {
  const std::string name = GetParam();
  auto robot = plugin::Registry::global().create<robot::Robot>(name);
  Task task;
  task.stride_length = name == "cassie" ? 0.1 : 0.25;
  task.duration = name == "cassie" ? 0.35 : 0.4;
  if (name == "cassie") task.pelvis_height = 0.95;
  task.ground_incline = 0.05;
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  auto lip = std::make_shared<const rom::Rom>(lip_rom(*robot, {2, 2, rom::Trainable::kBoth}));
  o.threads = 1;
  WalkingProblem serial(robot, task, o, lip);
  o.threads = 3;
  WalkingProblem threaded(robot, task, o, lip);
  ASSERT_EQ(serial.threads(), 1);
  ASSERT_EQ(threaded.threads(), 3);
  ASSERT_EQ(serial.hessian_structure().nnz(), threaded.hessian_structure().nnz());

  Eigen::VectorXd x = nominal_gait(serial);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < x.size(); ++i) x(i) += 1e-3 * u(rng);
  Eigen::VectorXd lam(serial.num_constraints());
  for (int i = 0; i < lam.size(); ++i) lam(i) = u(rng);
  for (int i = 0; i < lam.size(); i += 7) lam(i) = 0.0;  // some blocks' multipliers vanish in part

  const int m = serial.num_constraints(), nj = serial.jacobian_structure().nnz(), nh = serial.hessian_structure().nnz();
  Eigen::VectorXd g1(m), g3(m), j1(nj), j3(nj), h1(nh), h3(nh);
  ASSERT_TRUE(serial.constraints(x, g1));
  ASSERT_TRUE(threaded.constraints(x, g3));
  ASSERT_TRUE(serial.jacobian(x, j1));
  ASSERT_TRUE(threaded.jacobian(x, j3));
  ASSERT_TRUE(serial.hessian(x, 0.7, lam, h1));
  ASSERT_TRUE(threaded.hessian(x, 0.7, lam, h3));
  EXPECT_TRUE((g1.array() == g3.array()).all());
  EXPECT_TRUE((j1.array() == j3.array()).all());
  EXPECT_TRUE((h1.array() == h3.array()).all()) << "max |diff| " << (h1 - h3).cwiseAbs().maxCoeff();
  EXPECT_GT(h1.cwiseAbs().maxCoeff(), 0.0);
  // repeated calls on the threaded problem (the dynamic block assignment differs run to run)
  Eigen::VectorXd h3b(nh);
  ASSERT_TRUE(threaded.hessian(x, 0.7, lam, h3b));
  EXPECT_TRUE((h3b.array() == h1.array()).all());
}

INSTANTIATE_TEST_SUITE_P(Robots, WalkingThreadsTest, ::testing::Values("five_link", "cassie"),
                         [](const auto& info) { return info.param; });

TEST(ComDerivatives, AnalyticalMatchesAutomaticDifferentiation) {
  for (const char* name : {"five_link", "cassie"}) {
    auto robot = plugin::Registry::global().create<robot::Robot>(name);
    const auto& model = robot->model();
    multibody::DerivativeWorkspace ws(model);
    for (unsigned s = 0; s < 3; ++s) {
      const Eigen::VectorXd q = multibody::randomConfiguration(model, 40 + s);
      std::mt19937 rng(s);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      Eigen::VectorXd v(model.nv), a(model.nv);
      for (int i = 0; i < model.nv; ++i) v(i) = u(rng), a(i) = u(rng);
      multibody::PointDerivatives an, ad;
      multibody::comDerivatives(model, ws, q, v, a, an);
      multibody::comDerivativesAutoDiff(model, ws, q, v, a, ad);
      const double tol = 1e-12;
      EXPECT_LT((an.p - ad.p).norm(), tol) << name;
      EXPECT_LT((an.pdot - ad.pdot).norm(), tol) << name;
      EXPECT_LT((an.pddot - ad.pddot).norm(), tol) << name;
      EXPECT_LT((an.dp_dq - ad.dp_dq).cwiseAbs().maxCoeff(), tol) << name;
      EXPECT_LT((an.dpdot_dq - ad.dpdot_dq).cwiseAbs().maxCoeff(), tol) << name;
      EXPECT_LT((an.dpdot_dv - ad.dpdot_dv).cwiseAbs().maxCoeff(), tol) << name;
      EXPECT_LT((an.dpddot_dq - ad.dpddot_dq).cwiseAbs().maxCoeff(), tol) << name;
      EXPECT_LT((an.dpddot_dv - ad.dpddot_dv).cwiseAbs().maxCoeff(), tol) << name;
    }
  }
}

TEST(WalkingOptionsThreads, JsonAndResolution) {
  auto robot = plugin::Registry::global().create<robot::Robot>("five_link");
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  EXPECT_EQ(o.threads, 0);
  EXPECT_FALSE(o.to_json().contains("threads"));  // unchanged output unless set
  EXPECT_GE(o.resolved_threads(), 1);
  o.apply_json({{"threads", 2}}, *robot, "trajopt");
  EXPECT_EQ(o.threads, 2);
  EXPECT_EQ(o.resolved_threads(), 2);
  EXPECT_EQ(o.to_json().at("threads"), 2);
  EXPECT_THROW(o.apply_json({{"threads", -1}}, *robot, "trajopt"), InputError);
}

}  // namespace
