// WalkingProblem: structure, exact Jacobians against central differences, and the nominal gait.
#include <gtest/gtest.h>

#include "nlp_differences.h"

#include <random>

#include "romopt/common/error.h"
#include "romopt/control/swing_foot_spline.h"
#include "romopt/multibody/multibody.h"
#include "romopt/optim/nlp_problem.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_problem.h"

namespace {

using namespace romopt::trajopt;

std::shared_ptr<const romopt::robot::Robot> make_robot(const std::string& name) {
  return romopt::plugin::Registry::global().create<romopt::robot::Robot>(name);
}

Task task_for(const std::string& robot) {
  Task t;
  if (robot == "cassie") {
    t.stride_length = 0.2;
    t.pelvis_height = 0.95;
    t.duration = 0.35;
  } else {
    t.stride_length = 0.25;
    t.duration = 0.4;
  }
  return t;
}

/// Max over entries of |J − J_fd| / max(1, |J_fd|), with the worst block's name.
std::pair<double, std::string> jacobian_error(const WalkingProblem& p, const Eigen::VectorXd& x) {
  const int n = p.num_variables(), m = p.num_constraints();
  const Eigen::MatrixXd J = romopt::test::dense_jacobian(p, x);
  const Eigen::MatrixXd Jfd = romopt::test::central_difference_jacobian(p, x);
  double worst = 0;
  int worst_row = 0;
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < n; ++c) {
      const double err = std::abs(J(r, c) - Jfd(r, c)) / std::max(1.0, std::abs(Jfd(r, c)));
      if (err > worst) {
        worst = err;
        worst_row = r;
      }
    }
  std::string name;
  for (const auto& b : p.blocks())
    if (worst_row >= b.row && worst_row < b.row + b.rows) name = b.name;
  return {worst, name};
}

class WalkingProblemTest : public ::testing::TestWithParam<std::string> {};

TEST_P(WalkingProblemTest, StructureIsWellFormed) {
  auto robot = make_robot(GetParam());
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  o.knots = 5;
  WalkingProblem p(robot, task_for(GetParam()), o);
  EXPECT_TRUE(romopt::optim::check_problem(p).empty());
  EXPECT_GT(p.num_constraints(), 0);
}

TEST_P(WalkingProblemTest, JacobianMatchesCentralDifferences) {
  auto robot = make_robot(GetParam());
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  o.knots = 4;
  o.cop_margin = 0.1;
  o.swing_spline = {true, 0.06, 0.01};  // the swing-spline blocks too
  Task t = task_for(GetParam());
  t.ground_incline = 0.1;
  t.turning_rate = GetParam() == "cassie" ? 0.5 : 0.0;
  WalkingProblem p(robot, t, o);
  Eigen::VectorXd x = nominal_gait(p);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int i = 0; i < x.size(); ++i) x(i) += u(rng);
  const auto [err, block] = jacobian_error(p, x);
  EXPECT_LT(err, 1e-6) << "worst block: " << block;
}

TEST_P(WalkingProblemTest, NominalGaitHoldsTheStanceFoot) {
  auto robot = make_robot(GetParam());
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  WalkingProblem p(robot, task_for(GetParam()), o);
  NominalGaitReport rep;
  const Eigen::VectorXd x = nominal_gait(p, &rep);
  EXPECT_LT(rep.max_constraint_violation, 1e-9);
  Eigen::VectorXd g(p.num_constraints());
  ASSERT_TRUE(p.constraints(x, g));
  for (const auto& b : p.blocks())
    if (b.name.rfind("stance kinematics", 0) == 0) {
      const int m = p.stance_set().dim();
      EXPECT_LT(g.segment(b.row, m).lpNorm<Eigen::Infinity>(), 1e-9) << b.name;  // position level
    }
}

// The objective's gradient against central differences, every cost term on (u, v, v̇, λ, the
// input rate, Cassie's hip roll/yaw), without a ROM (R1) and with one whose inputs τ (n_τ = 2)
// move every variable after the first knot's; the cost is quadratic, so the differences are exact
// to rounding.
TEST_P(WalkingProblemTest, ObjectiveGradientMatchesCentralDifferences) {
  auto robot = make_robot(GetParam());
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  o.knots = 5;
  o.weights.u = 0.1, o.weights.v = 1.0, o.weights.vdot = 0.01, o.weights.lambda = 1e-3, o.weights.input_rate = 1e-2;
  o.weights.hip_roll_yaw = GetParam() == "cassie" ? 5.0 : 0.0;
  const romopt::rom::Rom lip = lip_rom(*robot, {2, 2, romopt::rom::Trainable::kBoth});
  auto with_tau = std::make_shared<romopt::rom::Rom>(lip.n_y(), 2, lip.embedding_basis(), lip.dynamics_basis());
  with_tau->embedding_signals = lip.embedding_signals;
  with_tau->set_theta_e(lip.theta_e());
  with_tau->set_theta_d(lip.theta_d());
  for (const std::shared_ptr<const romopt::rom::Rom>& rom : {std::shared_ptr<const romopt::rom::Rom>(),
                                                             std::shared_ptr<const romopt::rom::Rom>(with_tau)}) {
    WalkingProblem p(robot, task_for(GetParam()), o, rom);
    Eigen::VectorXd x = nominal_gait(p);
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int i = 0; i < x.size(); ++i) x(i) += u(rng);
    Eigen::VectorXd g(p.num_variables());
    ASSERT_TRUE(p.gradient(x, g));
    double worst = 0, f_plus = 0, f_minus = 0;
    int worst_i = 0;
    for (int i = 0; i < x.size(); ++i) {
      const double h = 1e-5 * std::max(1.0, std::abs(x(i)));
      Eigen::VectorXd a = x, b = x;
      a(i) += h;
      b(i) -= h;
      ASSERT_TRUE(p.objective(a, f_plus));
      ASSERT_TRUE(p.objective(b, f_minus));
      const double fd = (f_plus - f_minus) / (2 * h);
      const double err = std::abs(g(i) - fd) / std::max(1.0, std::abs(fd));
      if (err > worst) worst = err, worst_i = i;
    }
    EXPECT_LT(worst, 1e-7) << (rom ? "with a ROM (n_tau = 2)" : "R1") << ": variable " << worst_i << ", gradient "
                           << g(worst_i);
    EXPECT_GT(g.cwiseAbs().maxCoeff(), 1e-3);  // the cost terms are on at this x
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, WalkingProblemTest, ::testing::Values("five_link", "cassie"));

}  // namespace

namespace {

// constraints() alone and constraints() after jacobian() (the derivative code path) agree.
TEST_P(WalkingProblemTest, ValueAndDerivativePathsAgree) {
  auto robot = make_robot(GetParam());
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  o.knots = 4;
  WalkingProblem p(robot, task_for(GetParam()), o);
  Eigen::VectorXd x = nominal_gait(p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int i = 0; i < x.size(); ++i) x(i) += u(rng);
  Eigen::VectorXd g1(p.num_constraints()), g2(p.num_constraints()), jv(p.jacobian_structure().nnz());
  ASSERT_TRUE(p.constraints(x, g1));
  Eigen::VectorXd y = x;
  y(0) += 1.0;  // evaluate elsewhere, then come back through the Jacobian path
  ASSERT_TRUE(p.constraints(y, g2));
  ASSERT_TRUE(p.jacobian(x, jv));
  ASSERT_TRUE(p.constraints(x, g2));
  int worst = 0;
  const double err = (g1 - g2).cwiseAbs().maxCoeff(&worst);
  std::string name;
  for (const auto& b : p.blocks())
    if (worst >= b.row && worst < b.row + b.rows) name = b.name;
  EXPECT_LT(err, 1e-12) << name;
}

}  // namespace

namespace {

// The swing-spline rows are p_sw(q_k) − spline(t_k) computed independently (multibody
// kinematics and control::SwingFootSpline), for every interior knot, with the world x, y, z rows
// (x, z for the planar five-link); bounds ±tolerance; the middle-knot clearance gives way.
TEST_P(WalkingProblemTest, SwingSplineRowsAreTheFootToSplineOffset) {
  auto robot = make_robot(GetParam());
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  o.knots = 7;
  o.apply_json(nlohmann::json::parse(R"({"swing_spline": {"height": 0.07, "tolerance": 0.002}})"), *robot, "test");
  ASSERT_TRUE(o.swing_spline.enabled);
  EXPECT_EQ(o.to_json()["swing_spline"]["height"], 0.07);
  Task t = task_for(GetParam());
  t.ground_incline = 0.1;
  WalkingProblem p(robot, t, o);
  EXPECT_TRUE(romopt::optim::check_problem(p).empty());
  Eigen::VectorXd x = nominal_gait(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int i = 0; i < x.size(); ++i) x(i) += u(rng);
  Eigen::VectorXd g(p.num_constraints()), xl(x.size()), xu(x.size()), gl(g.size()), gu(g.size());
  ASSERT_TRUE(p.constraints(x, g));
  p.bounds(xl, xu, gl, gu);
  const auto& model = robot->model();
  const auto& foot = robot->spec().feet[p.swing_foot()];
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();
  for (const auto& pt : foot.points) c += pt.point / static_cast<double>(foot.points.size());
  for (const auto& a : p.geometry().landing_anchors) p1 += a / static_cast<double>(p.geometry().landing_anchors.size());
  romopt::multibody::Data<double> data(model);
  auto foot_point = [&](int k) {
    Eigen::VectorXd q = p.layout().knots[k].q.of(x);
    romopt::multibody::normalize<double>(model, q);
    romopt::multibody::forwardKinematics<double>(model, data, q);
    return romopt::multibody::pointPosition<double>(model, data, model.frameId(foot.frame), c);
  };
  const romopt::control::SwingFootSpline spline(foot_point(0), p1, p.geometry().normal(), 0.07, t.duration);
  const bool planar = GetParam() == "five_link";
  int found = 0;
  for (const auto& b : p.blocks()) {
    if (b.name.rfind("swing foot height", 0) == 0) {
      EXPECT_EQ(gl(b.row), 0.0) << b.name;  // no clearance lift
    }
    if (b.name.rfind("swing spline[", 0) != 0) continue;
    const int k = std::stoi(b.name.substr(13));
    ++found;
    ASSERT_EQ(b.rows, planar ? 2 : 3);
    const Eigen::Vector3d r = foot_point(k) - spline.position(k * p.time_step());
    Eigen::VectorXd want = r;
    if (planar) want = Eigen::Vector2d(r.x(), r.z());
    EXPECT_LT((g.segment(b.row, b.rows) - want).cwiseAbs().maxCoeff(), 1e-12) << b.name;
    EXPECT_EQ(gl(b.row), -0.002);
    EXPECT_EQ(gu(b.row), 0.002);
  }
  EXPECT_EQ(found, o.knots - 2);
}

TEST(WalkingOptionsTest, SwingSplineOptionIsCheckedAndOffByDefault) {
  auto robot = make_robot("five_link");
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  EXPECT_FALSE(o.swing_spline.enabled);
  EXPECT_TRUE(o.to_json()["swing_spline"].is_null());
  o.apply_json(nlohmann::json::parse(R"({"swing_spline": {}})"), *robot, "t");
  EXPECT_TRUE(o.swing_spline.enabled);
  EXPECT_EQ(o.swing_spline.height, 0.05);
  EXPECT_EQ(o.swing_spline.tolerance, 0.0);
  o.apply_json(nlohmann::json::parse(R"({"swing_spline": false})"), *robot, "t");
  EXPECT_FALSE(o.swing_spline.enabled);
  o.apply_json(nlohmann::json::parse(R"({"swing_spline": true})"), *robot, "t");
  EXPECT_TRUE(o.swing_spline.enabled);
  EXPECT_THROW(o.apply_json(nlohmann::json::parse(R"({"swing_spline": 0.05})"), *robot, "t"), romopt::InputError);
  try {
    o.apply_json(nlohmann::json::parse(R"({"swing_spline": {"hieght": 0.1}})"), *robot, "exp.json:/settings/trajopt");
    FAIL() << "no error";
  } catch (const romopt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/settings/trajopt/swing_spline/hieght"), std::string::npos) << e.what();
  }
  EXPECT_THROW(o.apply_json(nlohmann::json::parse(R"({"swing_spline": {"tolerance": -1}})"), *robot, "t"),
               romopt::InputError);
}

}  // namespace
