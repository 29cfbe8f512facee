// WalkingProblem::hessian against central differences of the exact Lagrangian gradient ∇f + Jᵀλ,
// on both robots, R1 and R2 (LIP; R2 has every block of R1 plus the ROM rows), central and
// forward differences, with incline, turning, CoP margin and the swing spline (the setup of
// walking_problem_test.cpp's Jacobian test).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "romopt/optim/nlp_problem.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_problem.h"
#include "romopt/trajopt/walking_solution.h"
#include "romopt/optim/nlp_solver.h"

namespace {

using namespace romopt::trajopt;

Task task_for(const std::string& robot) {
  Task t;
  if (robot == "cassie") {
    t.stride_length = 0.2;
    t.pelvis_height = 0.95;
    t.duration = 0.35;
    t.turning_rate = 0.5;
  } else {
    t.stride_length = 0.25;
    t.duration = 0.4;
  }
  t.ground_incline = 0.1;
  return t;
}

/// ∇f + Jᵀλ at x.
Eigen::VectorXd lagrangian_gradient(const WalkingProblem& p, const Eigen::VectorXd& x, double sigma,
                                    const Eigen::VectorXd& lambda) {
  const auto pat = p.jacobian_structure();
  Eigen::VectorXd g(p.num_variables()), jv(pat.nnz());
  EXPECT_TRUE(p.gradient(x, g));
  EXPECT_TRUE(p.jacobian(x, jv));
  g *= sigma;
  for (int k = 0; k < pat.nnz(); ++k) g(pat.cols[k]) += jv(k) * lambda(pat.rows[k]);
  return g;
}

struct HessianCase {
  std::string robot;
  bool rom;
  bool forward = false;  ///< the Hessian by forward (the default) instead of central differences
};

class WalkingHessianTest : public ::testing::TestWithParam<HessianCase> {};

TEST_P(WalkingHessianTest, MatchesCentralDifferencesOfTheLagrangianGradient) {
  const HessianCase c = GetParam();
  auto robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>(c.robot);
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  o.knots = 4;
  o.cop_margin = 0.1;
  o.weights.input_rate = 1e-3;  // every cost term on
  o.weights.lambda = 1e-4;
  o.swing_spline = {true, 0.06, 0.01};  // the swing-spline blocks (a block kind the Hessian code does not name)
  std::shared_ptr<const romopt::rom::Rom> rom;
  if (c.rom) rom = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot, {2, 2, romopt::rom::Trainable::kBoth}));
  WalkingProblem p(robot, task_for(c.robot), o, rom);
  p.set_hessian_differences(c.forward ? WalkingProblem::HessianDifferences::kForward
                                      : WalkingProblem::HessianDifferences::kCentral);
  const auto issues = romopt::optim::check_problem(p);
  EXPECT_TRUE(issues.empty()) << issues.front();
  ASSERT_TRUE(p.has_hessian());

  const int n = p.num_variables(), m = p.num_constraints();
  std::mt19937 rng(c.rom ? 5 : 3);
  std::uniform_real_distribution<double> u(-0.05, 0.05), ul(-1.0, 1.0);
  const int trials = c.robot == "cassie" ? 1 : 2;  // Cassie: seconds per trial
  for (int trial = 0; trial < trials; ++trial) {
    Eigen::VectorXd x = nominal_gait(p);
    for (int i = 0; i < n; ++i) x(i) += u(rng);
    Eigen::VectorXd lambda(m);
    for (int i = 0; i < m; ++i) lambda(i) = ul(rng);
    const double sigma = 0.5 + 0.5 * ul(rng);

    const auto hp = p.hessian_structure();
    Eigen::VectorXd hv(hp.nnz());
    ASSERT_TRUE(p.hessian(x, sigma, lambda, hv));
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < hp.nnz(); ++k) {
      ASSERT_GE(hp.rows[k], hp.cols[k]);
      H(hp.rows[k], hp.cols[k]) = hv(k);
      H(hp.cols[k], hp.rows[k]) = hv(k);
    }
    Eigen::MatrixXd Hfd(n, n);
    for (int i = 0; i < n; ++i) {
      const double e = 1e-6 * std::max(1.0, std::abs(x(i)));
      Eigen::VectorXd a = x, b = x;
      a(i) += e;
      b(i) -= e;
      Hfd.col(i) = (lagrangian_gradient(p, a, sigma, lambda) - lagrangian_gradient(p, b, sigma, lambda)) / (2 * e);
    }
    Hfd = (0.5 * (Hfd + Hfd.transpose())).eval();
    double worst = 0;
    int wr = 0, wc = 0;
    for (int r = 0; r < n; ++r)
      for (int col = 0; col <= r; ++col) {
        const double err = std::abs(H(r, col) - Hfd(r, col)) / std::max(1.0, std::abs(Hfd(r, col)));
        if (err > worst) worst = err, wr = r, wc = col;
      }
    std::printf("%s %s (%s differences): %d Hessian nonzeros, worst relative difference %.2e\n", c.robot.c_str(),
                c.rom ? "R2" : "R1", c.forward ? "forward" : "central", hp.nnz(), worst);
    // The difference includes the test's own central-difference error (step 1e-6).
    EXPECT_LT(worst, c.forward ? 1e-4 : 2e-5) << c.robot << (c.rom ? " R2" : " R1") << ": worst entry (" << wr << ", " << wc
                           << "): hessian " << H(wr, wc) << ", differences " << Hfd(wr, wc);
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, WalkingHessianTest,
                         ::testing::Values(HessianCase{"five_link", false}, HessianCase{"five_link", true},
                                           HessianCase{"five_link", true, true}, HessianCase{"cassie", true},
                                           HessianCase{"cassie", false, true}),
                         [](const auto& info) {
                           std::string s = info.param.robot + (info.param.rom ? "_R2" : "_R1");
                           if (info.param.forward) s += "_forward";
                           return s;
                         });

}  // namespace

namespace {

// The five-link's centre task (stride 0.25 m, 0.4 s) with its default options at `knots` knots.
struct FiveLinkStride {
  std::shared_ptr<const romopt::robot::Robot> robot;
  WalkingOptions options;
  Task task;
};
FiveLinkStride five_link_stride(int knots) {
  FiveLinkStride f;
  f.robot = romopt::plugin::Registry::global().create<romopt::robot::Robot>("five_link");
  f.options = WalkingOptions::defaults_for(*f.robot);
  f.options.knots = knots;
  f.task.stride_length = 0.25;
  f.task.duration = 0.4;
  return f;
}

// Ipopt uses the exact Hessian by default; "hessian_approximation": "limited-memory" still forces
// L-BFGS (then hessian() is never called). Five-link, 6 knots, R1. (L-BFGS needs ~500 iterations
// here, so it is only run for 20 and the costs are compared in bench_trajopt, docs/notes/2026-12-trajopt.md ("Exact Hessian vs limited-memory").)
TEST(WalkingHessianSolve, ExactByDefaultLimitedMemoryStillSelectable) {
  auto& reg = romopt::plugin::Registry::global();
  const auto [robot, o, t] = five_link_stride(6);
  nlohmann::json so = {{"tol", 1e-6}, {"constr_viol_tol", 1e-8}, {"bound_relax_factor", 1e-10}, {"max_iter", 3000}};
  {
    auto solver = reg.create<romopt::optim::NlpSolver>("ipopt", so);
    WalkingProblem p(robot, t, o);
    const WalkingSolution s = solve_walking(p, *solver, romopt::optim::NlpStart(nominal_gait(p)));
    ASSERT_TRUE(s.solved) << s.result.message;
    EXPECT_LT(s.violation.max, 1e-6);
    // what this protects: Ipopt used the exact Hessian (L-BFGS needs ~500 iterations here); a
    // bound an order of magnitude below that, not a count, so that the BLAS's rounding cannot move
    // the test across it
    EXPECT_LT(s.result.iterations, 60);
    EXPECT_GE(p.hessian_calls(), s.result.iterations);  // one per iteration
  }
  so["hessian_approximation"] = "limited-memory";
  so["max_iter"] = 20;
  auto solver = reg.create<romopt::optim::NlpSolver>("ipopt", so);
  WalkingProblem p(robot, t, o);
  const WalkingSolution s = solve_walking(p, *solver, romopt::optim::NlpStart(nominal_gait(p)));
  EXPECT_EQ(s.result.iterations, 20);
  EXPECT_EQ(p.hessian_calls(), 0);
}

// The first-order retry (solve_walking): a Cassie task of the transfer run's first iteration
// (stride 0.20 m, incline +0.30 rad, turning +0.31 rad/s, pelvis 0.8 m; 10 knots, centre of
// pressure margin 0.2, swing spline) where the exact Hessian needs an inertia correction at nearly
// every iteration and crawls (512 iterations to converge), while L-BFGS from the same nominal gait
// converges in 141 iterations to cost 1.2512 (docs/notes/2026-12-trajopt.md, "The transfer run's two cold R1 failures, traced"). The crawl is stopped after 50
// regularized iterations in a row, well before max_iter.
TEST(WalkingHessianSolve, AnExactSolveThatCrawlsIsRetriedWithoutTheHessian) {
  auto& reg = romopt::plugin::Registry::global();
  auto robot = reg.create<romopt::robot::Robot>("cassie");
  WalkingOptions o = WalkingOptions::defaults_for(*robot);
  o.apply_json({{"knots", 10}, {"weights", {{"u", 2e-4}, {"v", 0.1}, {"vdot", 1e-5}}}, {"cop_margin", 0.2},
                {"swing_spline", {{"height", 0.1}, {"tolerance", 0.0}}}},
               *robot, "trajopt");
  const Task t = Task::from_json({{"duration", 0.35}, {"ground_incline", 0.2956970086448687}, {"pelvis_height", 0.8},
                                  {"stride_length", 0.20305105728067344}, {"turning_rate", 0.30529005042808177}},
                                 "task");
  nlohmann::json so = {{"mumps_pivot_order", 5}, {"tol", 1e-6}, {"constr_viol_tol", 1e-8},
                       {"bound_relax_factor", 1e-10}, {"max_iter", 3000}};
  auto solver = reg.create<romopt::optim::NlpSolver>("ipopt", so);
  WalkingProblem p(robot, t, o);
  const WalkingSolution s = solve_walking(p, *solver, romopt::optim::NlpStart(nominal_gait(p)));
  EXPECT_TRUE(s.first_order_retry);
  EXPECT_EQ(s.retry_reason, "regularized");
  EXPECT_GE(s.exact_hessian_iterations, 50);
  EXPECT_LT(s.exact_hessian_iterations, 150);
  ASSERT_TRUE(s.solved) << s.result.message;
  EXPECT_LT(s.violation.max, 1e-6);
  EXPECT_NEAR(s.cost, 1.2512, 1e-3);
  const nlohmann::json j = s.to_json(p);
  EXPECT_EQ(j["solver"]["first_order_retry"]["reason"], "regularized");
  EXPECT_TRUE(j["solver"]["first_order_retry"]["solved"].get<bool>());
}

// A solve that runs out of iterations with the exact Hessian is retried too; when the retry fails
// as well, the result is the first solve's (five-link, 3 iterations).
TEST(WalkingHessianSolve, AnIterationLimitIsRetriedAndAFailedRetryKeepsTheFirstResult) {
  auto& reg = romopt::plugin::Registry::global();
  const auto [robot, o, t] = five_link_stride(6);
  auto solver = reg.create<romopt::optim::NlpSolver>("ipopt", {{"max_iter", 3}});
  WalkingProblem p(robot, t, o);
  const WalkingSolution s = solve_walking(p, *solver, romopt::optim::NlpStart(nominal_gait(p)));
  EXPECT_TRUE(s.first_order_retry);
  EXPECT_EQ(s.retry_reason, "iteration_limit");
  EXPECT_EQ(s.exact_hessian_iterations, 3);
  EXPECT_FALSE(s.solved);
  EXPECT_EQ(s.result.status, romopt::optim::NlpStatus::kIterationLimit);
  EXPECT_GE(p.hessian_calls(), 3);  // the first solve's; the retry calls none
}

// The ipopt plugin's kkt_solver "block_ldl" on a walking problem (five-link, 20 knots, R1 and R2
// from the nominal gait): the same optimum as MUMPS, the constraints held.
TEST(WalkingHessianSolve, BlockLdlKktSolverReachesMumpssOptimum) {
  auto& reg = romopt::plugin::Registry::global();
  const auto [robot, o, t] = five_link_stride(20);
  const nlohmann::json so = {{"tol", 1e-6}, {"constr_viol_tol", 1e-8}, {"bound_relax_factor", 1e-10}};
  nlohmann::json so_ldl = so;
  so_ldl["kkt_solver"] = "block_ldl";
  auto mumps = reg.create<romopt::optim::NlpSolver>("ipopt", so);
  auto ldl = reg.create<romopt::optim::NlpSolver>("ipopt", so_ldl);
  auto lip = std::make_shared<const romopt::rom::Rom>(lip_rom(*robot, {2, 2, romopt::rom::Trainable::kBoth}));
  for (const bool with_rom : {false, true}) {
    WalkingProblem a(robot, t, o, with_rom ? lip : nullptr), b(robot, t, o, with_rom ? lip : nullptr);
    const WalkingSolution sa = solve_walking(a, *mumps, romopt::optim::NlpStart(nominal_gait(a)));
    const WalkingSolution sb = solve_walking(b, *ldl, romopt::optim::NlpStart(nominal_gait(b)));
    ASSERT_TRUE(sa.solved && sb.solved) << sa.result.message << " / " << sb.result.message;
    EXPECT_EQ(sb.result.details["kkt_solver"], "block_ldl");
    EXPECT_EQ(sb.result.details["kkt_fallbacks"], 0) << (with_rom ? "R2" : "R1");
    EXPECT_EQ(sb.result.details["kkt_reanalyses"], 0) << (with_rom ? "R2" : "R1");
    EXPECT_NEAR(sb.cost, sa.cost, 1e-5 * sa.cost) << (with_rom ? "R2" : "R1");
    EXPECT_LT(sb.violation.max, 1e-6);
  }
}

}  // namespace
