#pragma once
// Test helpers for an NlpProblem's derivatives: its Jacobian as a dense matrix, and the central
// differences of its constraints to compare it with.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "romopt/optim/nlp_problem.h"

namespace romopt::test {

/// jacobian() at x scattered into an m × n matrix (a failed evaluation fails the test).
inline Eigen::MatrixXd dense_jacobian(const optim::NlpProblem& p, const Eigen::VectorXd& x) {
  const optim::SparsityPattern s = p.jacobian_structure();
  Eigen::VectorXd v(s.nnz());
  EXPECT_TRUE(p.jacobian(x, v));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(p.num_constraints(), p.num_variables());
  for (int k = 0; k < s.nnz(); ++k) J(s.rows[k], s.cols[k]) += v[k];
  return J;
}

/// Column i: (g(x + h e_i) − g(x − h e_i)) / 2h with h = step · max(1, |x_i|) (a failed
/// evaluation fails the test).
inline Eigen::MatrixXd central_difference_jacobian(const optim::NlpProblem& p, const Eigen::VectorXd& x,
                                                   double step = 1e-6) {
  const int n = p.num_variables(), m = p.num_constraints();
  Eigen::MatrixXd F(m, n);
  Eigen::VectorXd gp(m), gm(m);
  for (int i = 0; i < n; ++i) {
    const double h = step * std::max(1.0, std::abs(x(i)));
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    EXPECT_TRUE(p.constraints(xp, gp));
    EXPECT_TRUE(p.constraints(xm, gm));
    F.col(i) = (gp - gm) / (2 * h);
  }
  return F;
}

}  // namespace romopt::test
