// The conformance data itself: tabulated optima satisfy the KKT conditions in the convention of
// nlp_problem.h, derivatives match central finite differences, and the KKT multiplier recovery
// of core reproduces the tabulated multipliers from x* alone.
#include <gtest/gtest.h>

#include <cmath>

#include "nlp_test_problems.h"
#include "romopt/optim/kkt_multipliers.h"
#include "romopt/optim/nlp_evaluator.h"

namespace romopt::optim::testing {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

class TabulatedOptimum : public ::testing::TestWithParam<TestProblem> {};

TEST_P(TabulatedOptimum, SatisfiesKkt) {
  const TestProblem& p = GetParam();
  SCOPED_TRACE(p.name + ": " + p.source);
  ASSERT_EQ(p.x_star.size(), p.n);
  ASSERT_EQ(p.lambda_g_star.size(), p.m);
  ASSERT_EQ(p.lambda_x_star.size(), p.n);
  EXPECT_NEAR(p.f(p.x_star), p.f_star, 1e-12 * std::max(1.0, std::abs(p.f_star)));
  // Stationarity ∇f + Jᵀλ_g + λ_x = 0.
  const VectorXd r = p.grad(p.x_star) + p.jac(p.x_star).transpose() * p.lambda_g_star + p.lambda_x_star;
  EXPECT_LE(r.cwiseAbs().maxCoeff(), 1e-12);
  // Feasibility, sign and complementarity.
  const VectorXd g = p.g(p.x_star);
  const double tol = 1e-12;
  for (int i = 0; i < p.m; ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    EXPECT_GE(g[i], p.g_lb[i] - tol);
    EXPECT_LE(g[i], p.g_ub[i] + tol);
    const double l = p.lambda_g_star[i];
    if (l > 0) { EXPECT_NEAR(g[i], p.g_ub[i], tol); }
    if (l < 0) { EXPECT_NEAR(g[i], p.g_lb[i], tol); }
  }
  for (int j = 0; j < p.n; ++j) {
    SCOPED_TRACE("variable " + std::to_string(j));
    EXPECT_GE(p.x_star[j], p.x_lb[j] - tol);
    EXPECT_LE(p.x_star[j], p.x_ub[j] + tol);
    const double l = p.lambda_x_star[j];
    if (l > 0) { EXPECT_NEAR(p.x_star[j], p.x_ub[j], tol); }
    if (l < 0) { EXPECT_NEAR(p.x_star[j], p.x_lb[j], tol); }
  }
  // Second-order sufficiency on the null space of the strongly active constraints is not
  // checked; the problems' published optima are local minima.
}

TEST_P(TabulatedOptimum, KktRecoveryReproducesMultipliers) {
  const TestProblem& p = GetParam();
  TestNlp nlp(p);
  const KktMultipliers k = recover_kkt_multipliers(nlp, p.x_star);
  ASSERT_TRUE(k.ok) << k.message;
  EXPECT_LE(k.stationarity, 1e-10);
  if (p.m > 0) { EXPECT_LE((k.lambda_g - p.lambda_g_star).cwiseAbs().maxCoeff(), 1e-9); }
  EXPECT_LE((k.lambda_x - p.lambda_x_star).cwiseAbs().maxCoeff(), 1e-9);
  // And from a slightly perturbed point (what a solver with tolerance 1e-7 returns).
  const VectorXd xp = p.x_star + 1e-8 * VectorXd::LinSpaced(p.n, 1, -1);
  const KktMultipliers kp = recover_kkt_multipliers(nlp, xp);
  ASSERT_TRUE(kp.ok) << kp.message;
  if (p.m > 0) { EXPECT_LE((kp.lambda_g - p.lambda_g_star).cwiseAbs().maxCoeff(), 1e-5); }
  EXPECT_LE((kp.lambda_x - p.lambda_x_star).cwiseAbs().maxCoeff(), 1e-5);
}

void check_derivatives(const NlpProblem& nlp, const VectorXd& x, const VectorXd& lambda,
                       double sigma) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  NlpEvaluator ev(nlp);
  const double h = 1e-6;
  VectorXd grad(n), jv(ev.jac_nnz());
  ASSERT_TRUE(ev.gradient(x.data(), grad.data()));
  ASSERT_TRUE(ev.jacobian(x.data(), jv.data()));
  MatrixXd J = MatrixXd::Zero(m, n);
  const auto js = nlp.jacobian_structure();
  for (int k = 0; k < js.nnz(); ++k) J(js.rows[k], js.cols[k]) += jv[k];
  // Lagrangian gradient for the Hessian check.
  auto lag_grad = [&](const VectorXd& y) {
    VectorXd gr(n), v(ev.jac_nnz());
    EXPECT_TRUE(ev.gradient(y.data(), gr.data()));
    EXPECT_TRUE(ev.jacobian(y.data(), v.data()));
    gr *= sigma;
    for (int k = 0; k < js.nnz(); ++k) gr[js.cols[k]] += v[k] * lambda[js.rows[k]];
    return gr;
  };
  MatrixXd H = MatrixXd::Zero(n, n);
  if (nlp.has_hessian()) {
    VectorXd hv(ev.hess_nnz());
    ASSERT_TRUE(ev.hessian(x.data(), sigma, lambda.data(), hv.data()));
    const auto hs = nlp.hessian_structure();
    for (int k = 0; k < hs.nnz(); ++k) {
      H(hs.rows[k], hs.cols[k]) += hv[k];
      if (hs.rows[k] != hs.cols[k]) H(hs.cols[k], hs.rows[k]) += hv[k];
    }
  }
  for (int j = 0; j < n; ++j) {
    VectorXd xp = x, xm = x;
    xp[j] += h, xm[j] -= h;
    double fp, fm;
    ASSERT_TRUE(ev.objective(xp.data(), fp));
    ASSERT_TRUE(ev.objective(xm.data(), fm));
    const double scale = std::max(1.0, std::abs(grad[j]));
    EXPECT_NEAR(grad[j], (fp - fm) / (2 * h), 1e-6 * scale) << "gradient " << j;
    VectorXd gp(m), gm(m);
    ASSERT_TRUE(ev.constraints(xp.data(), gp.data()));
    ASSERT_TRUE(ev.constraints(xm.data(), gm.data()));
    for (int i = 0; i < m; ++i)
      EXPECT_NEAR(J(i, j), (gp[i] - gm[i]) / (2 * h), 1e-6 * std::max(1.0, std::abs(J(i, j))))
          << "Jacobian (" << i << ", " << j << ")";
    if (nlp.has_hessian()) {
      const VectorXd col = (lag_grad(xp) - lag_grad(xm)) / (2 * h);
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(H(i, j), col[i], 1e-5 * std::max(1.0, std::abs(H(i, j))))
            << "Hessian (" << i << ", " << j << ")";
    }
  }
}

TEST_P(TabulatedOptimum, DerivativesMatchFiniteDifferences) {
  const TestProblem& p = GetParam();
  TestNlp nlp(p);
  const VectorXd lambda = VectorXd::LinSpaced(p.m, 0.3, -0.7);
  check_derivatives(nlp, p.x0 + 0.1 * VectorXd::Ones(p.n), lambda, 0.7);
  check_derivatives(nlp, p.x_star, p.lambda_g_star, 1.0);
}

std::string name_of(const ::testing::TestParamInfo<TestProblem>& info) { return info.param.name; }
INSTANTIATE_TEST_SUITE_P(Nlp, TabulatedOptimum, ::testing::ValuesIn(optimal_problems()), name_of);

TEST(TestProblems, AtLeastTenWithPublishedOptima) { EXPECT_GE(optimal_problems().size(), 10u); }

TEST(TestProblems, FailureProblemsDerivatives) {
  TestNlp nlp(problem("infeasible"));
  check_derivatives(nlp, VectorXd::Constant(2, 0.3), VectorXd::Constant(2, 0.5), 1.0);
}

TEST(TestProblems, FailureModesAreDetectedByTheEvaluator) {
  for (int mode : {0, 1, 2}) {
    TestNlp nlp(problem("hs035_fails_gradient"), true, mode);
    NlpEvaluator ev(nlp);
    VectorXd x = problem("hs035").x0, grad(3);
    double f;
    EXPECT_TRUE(ev.objective(x.data(), f));
    EXPECT_FALSE(ev.gradient(x.data(), grad.data()));
    EXPECT_EQ(ev.first_failure(), NlpEvaluation::kGradient);
    EXPECT_NE(ev.first_failure_message().find("gradient"), std::string::npos);
  }
}

TEST(TestProblems, LuksanVlcek1Derivatives) {
  LuksanVlcek1 nlp(9);
  EXPECT_TRUE(check_problem(nlp).empty());
  VectorXd x = nlp.x0() * 0.5 + VectorXd::LinSpaced(9, 0.1, 0.5);
  check_derivatives(nlp, x, VectorXd::LinSpaced(7, -1, 1), 0.8);
}

}  // namespace
}  // namespace romopt::optim::testing
