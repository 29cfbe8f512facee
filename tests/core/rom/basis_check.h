#pragma once
// Checks any Basis against central finite differences (shared by the core ROM tests and the basis
// plugin conformance suite).
#include <gtest/gtest.h>

#include <random>

#include "romopt/rom/basis.h"

namespace romopt::rom::testing {

inline double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

inline Eigen::VectorXd random_vector(int n, std::mt19937& rng, double lo = -1.0, double hi = 1.0) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

/// ∂φ/∂x by central differences.
inline Eigen::MatrixXd fd_jacobian(const Basis& b, const Eigen::VectorXd& x, double h = 1e-6) {
  Eigen::MatrixXd J(b.size(), b.input_size());
  for (int i = 0; i < b.input_size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    J.col(i) = (b.values(xp) - b.values(xm)) / (2 * h);
  }
  return J;
}

/// d/dt [J(x + t ẋ) ẋ] at t = 0 by central differences of the exact Jacobian.
inline Eigen::VectorXd fd_second_order(const Basis& b, const Eigen::VectorXd& x, const Eigen::VectorXd& xd,
                                       double h = 1e-6) {
  return (b.jacobian_matrix(x + h * xd) * xd - b.jacobian_matrix(x - h * xd) * xd) / (2 * h);
}

/// Sizes, finiteness, Jacobian and second-order term vs finite differences, eval_all consistency,
/// and the description's required fields, at one (x, ẋ).
inline void check_basis_at(const Basis& b, const Eigen::VectorXd& x, const Eigen::VectorXd& xd, double tol = 1e-6) {
  ASSERT_EQ(x.size(), b.input_size());
  const Eigen::VectorXd phi = b.values(x);
  ASSERT_EQ(phi.size(), b.size());
  ASSERT_TRUE(phi.allFinite());
  const Eigen::MatrixXd J = b.jacobian_matrix(x);
  ASSERT_EQ(J.rows(), b.size());
  ASSERT_EQ(J.cols(), b.input_size());
  EXPECT_LT(rel_err(J, fd_jacobian(b, x)), tol) << "Jacobian vs central differences";
  const Eigen::VectorXd s = b.second_order_term(x, xd);
  ASSERT_EQ(s.size(), b.size());
  EXPECT_LT(rel_err(s, fd_second_order(b, x, xd)), tol) << "second-order term vs d/dt (J xdot)";
  // Second differences of φ itself along ẋ (independent of the Jacobian; looser).
  const double h = 1e-4;
  const Eigen::VectorXd s2 = (b.values(x + h * xd) - 2 * phi + b.values(x - h * xd)) / (h * h);
  EXPECT_LT(rel_err(s, s2), 1e-4) << "second-order term vs second differences of phi";
  Eigen::VectorXd p2, s3;
  Eigen::MatrixXd J2;
  b.eval_all(x, xd, &p2, &J2, &s3);
  EXPECT_EQ(p2, phi);
  EXPECT_EQ(J2, J);
  EXPECT_EQ(s3, s);
  const auto d = b.description();
  ASSERT_TRUE(d.is_object());
  EXPECT_TRUE(d.contains("type") && d["type"].is_string());
  EXPECT_EQ(d.at("input_size"), b.input_size());
  EXPECT_EQ(d.at("size"), b.size());
  EXPECT_EQ(b.feature_names().size(), static_cast<std::size_t>(b.size()));
}

}  // namespace romopt::rom::testing
