// The coloured finite-difference Hessian of the Lagrangian against exact Hessians: the sparse
// Lukšan–Vlček problem (banded: a fixed number of colours for any n) and the small dense test
// problems, at a non-optimal point with arbitrary multipliers.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "nlp_test_problems.h"
#include "romopt/optim/lagrangian_hessian_fd.h"

namespace {

using namespace romopt::optim;
namespace tp_ns = romopt::optim::testing;

/// Dense symmetric matrix from a lower-triangle pattern and values.
Eigen::MatrixXd dense(const SparsityPattern& p, const Eigen::VectorXd& v, int n) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < p.nnz(); ++k) {
    H(p.rows[k], p.cols[k]) += v[k];
    if (p.rows[k] != p.cols[k]) H(p.cols[k], p.rows[k]) += v[k];
  }
  return H;
}

Eigen::MatrixXd exact(const NlpProblem& p, const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda) {
  const SparsityPattern hp = p.hessian_structure();
  Eigen::VectorXd hv(hp.nnz());
  EXPECT_TRUE(p.hessian(x, sigma, lambda, hv));
  return dense(hp, hv, p.num_variables());
}

TEST(LagrangianHessianFd, ColouringSeparatesColumnsSharingARow) {
  // arrow: column 0 touches every row, the others only the diagonal and row 0
  SparsityPattern lower;
  const int n = 6;
  for (int i = 0; i < n; ++i) lower.add(i, 0), lower.add(i, i);
  int colors = 0;
  const std::vector<int> c = color_symmetric_columns(lower, n, colors);
  EXPECT_EQ(colors, n);  // every pair of columns meets in row 0
  // a tridiagonal matrix needs 3 colours
  SparsityPattern tri;
  for (int i = 0; i < 10; ++i) {
    tri.add(i, i);
    if (i) tri.add(i, i - 1);
  }
  const std::vector<int> ct = color_symmetric_columns(tri, 10, colors);
  EXPECT_EQ(colors, 3);
  for (int i = 0; i < 10; ++i)
    for (int j = i + 1; j < std::min(10, i + 3); ++j) EXPECT_NE(ct[i], ct[j]) << i << " " << j;
}

TEST(LagrangianHessianFd, MatchesTheExactSparseHessian) {
  for (int n : {10, 200}) {
    tp_ns::LuksanVlcek1 p(n);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd x = p.x0(), lambda(n - 2);
    for (int i = 0; i < n; ++i) x[i] += 0.3 * u(rng);
    for (int i = 0; i < n - 2; ++i) lambda[i] = 2 * u(rng);
    const double sigma = 0.7;
    const FdHessian h = lagrangian_hessian_fd(p, x, sigma, lambda);
    ASSERT_TRUE(h.ok) << h.message;
    // banded pattern of half-bandwidth 2 (from the Jacobian's 3 consecutive variables per row):
    // distance-2 colouring needs 5 colours whatever n is
    EXPECT_EQ(h.colors, 5) << "n " << n;
    EXPECT_EQ(h.gradient_probes, n);
    for (int k = 0; k < h.pattern.nnz(); ++k) EXPECT_GE(h.pattern.rows[k], h.pattern.cols[k]);
    const Eigen::MatrixXd H = dense(h.pattern, h.values, n), E = exact(p, x, sigma, lambda);
    // every exact nonzero is in the FD pattern
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (E(i, j) != 0.0) {
          EXPECT_NE(H(i, j), 0.0) << i << "," << j;
        }
    // central differences with h = 1e-5 of exact gradients: O(h²) + roundoff ≈ 1e-8 relative
    EXPECT_LT((H - E).cwiseAbs().maxCoeff(), 1e-6 * E.cwiseAbs().maxCoeff()) << "n " << n;
  }
}

TEST(LagrangianHessianFd, MatchesTheDenseTestProblems) {
  int checked = 0;
  for (const auto& tp : tp_ns::optimal_problems()) {
    if (!tp.hess) continue;
    tp_ns::TestNlp p(tp);
    Eigen::VectorXd x = tp.x_star.size() ? tp.x_star : tp.x0;
    x.array() += 0.05;
    Eigen::VectorXd lambda = Eigen::VectorXd::LinSpaced(tp.m, 0.5, -1.5);
    const FdHessian h = lagrangian_hessian_fd(p, x, 1.0, lambda);
    ASSERT_TRUE(h.ok) << tp.name << ": " << h.message;
    const Eigen::MatrixXd E = tp.hess(x, 1.0, lambda), H = dense(h.pattern, h.values, tp.n);
    EXPECT_LT((H - E).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, E.cwiseAbs().maxCoeff())) << tp.name;
    EXPECT_TRUE(H.isApprox(H.transpose())) << tp.name;
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

TEST(LagrangianHessianFd, AFailingEvaluationIsReported) {
  for (const auto& tp : tp_ns::failure_problems()) {
    if (tp.failing != NlpEvaluation::kJacobian) continue;
    tp_ns::TestNlp p(tp, false, 1);
    const FdHessian h = lagrangian_hessian_fd(p, tp.x0, 1.0, Eigen::VectorXd::Ones(tp.m));
    EXPECT_FALSE(h.ok);
    EXPECT_NE(h.message.find("jacobian"), std::string::npos) << h.message;
    return;
  }
  GTEST_SKIP() << "no failing-Jacobian test problem";
}

}  // namespace
