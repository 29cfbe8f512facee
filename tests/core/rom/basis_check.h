#pragma once
// Checks any Basis against central finite differences (shared by the core ROM tests and the basis
// plugin conformance suite): check_basis_at (eval, jacobian, second_order) and check_motion_at
// (motion: φ̇, φ̈ and their derivatives).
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

/// ∂f/∂v by central differences of a vector function f(v).
template <class F>
Eigen::MatrixXd fd_matrix(const F& f, const Eigen::VectorXd& v, double h = 1e-6) {
  Eigen::MatrixXd D;
  for (int i = 0; i < v.size(); ++i) {
    Eigen::VectorXd vp = v, vm = v;
    vp[i] += h;
    vm[i] -= h;
    const Eigen::VectorXd c = (f(vp) - f(vm)) / (2 * h);
    if (i == 0) D.resize(c.size(), v.size());
    D.col(i) = c;
  }
  return D;
}

/// Basis::motion at one (x, ẋ, ẍ): sizes; consistency with eval/jacobian/second_order (φ̇ = J ẋ,
/// φ̈ = J ẍ + (∂²φ)[ẋ, ẋ]); every derivative matrix vs central differences of the lower-order
/// quantities (∂φ̇/∂x of J ẋ, ∂φ̈/∂x and ∂φ̈/∂ẋ of φ̈, J of φ, φ̇ and φ̈); φ̇, φ̈ vs differences of
/// φ along the path x + t ẋ + t²/2 ẍ; reuse of the output's storage.
inline void check_motion_at(const Basis& b, const Eigen::VectorXd& x, const Eigen::VectorXd& xd,
                            const Eigen::VectorXd& xdd, double tol = 1e-6) {
  const int n = b.input_size(), m = b.size();
  BasisMotion mo;
  b.motion(x, xd, xdd, mo);
  ASSERT_EQ(mo.phi.size(), m);
  ASSERT_EQ(mo.phidot.size(), m);
  ASSERT_EQ(mo.phiddot.size(), m);
  for (const Eigen::MatrixXd* a : {&mo.J, &mo.dphidot_dx, &mo.dphiddot_dx, &mo.dphiddot_dxdot}) {
    ASSERT_EQ(a->rows(), m);
    ASSERT_EQ(a->cols(), n);
    ASSERT_TRUE(a->allFinite());
  }
  // Consistency with the other methods.
  const Eigen::MatrixXd J = b.jacobian_matrix(x);
  EXPECT_LT(rel_err(mo.phi, b.values(x)), 1e-13) << "phi vs eval";
  EXPECT_LT(rel_err(mo.J, J), 1e-13) << "J vs jacobian";
  EXPECT_LT(rel_err(mo.phidot, J * xd), 1e-12) << "phidot vs J xdot";
  EXPECT_LT(rel_err(mo.phiddot, J * xdd + b.second_order_term(x, xd)), 1e-12)
      << "phiddot vs J xddot + second_order";
  auto at = [&](const Eigen::VectorXd& x1, const Eigen::VectorXd& xd1, const Eigen::VectorXd& xdd1) {
    return b.motion_at(x1, xd1, xdd1);
  };
  // Derivative matrices vs central differences of the lower-order quantities.
  EXPECT_LT(rel_err(mo.J, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return at(v, xd, xdd).phi; }, x)), tol)
      << "J vs d phi/dx";
  EXPECT_LT(rel_err(mo.J, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return at(x, v, xdd).phidot; }, xd)), tol)
      << "J vs d phidot/dxdot";
  EXPECT_LT(rel_err(mo.J, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return at(x, xd, v).phiddot; }, xdd)), tol)
      << "J vs d phiddot/dxddot";
  EXPECT_LT(rel_err(mo.dphidot_dx, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return b.jacobian_matrix(v) * xd; }, x)),
            tol)
      << "dphidot_dx vs d(J xdot)/dx";
  EXPECT_LT(rel_err(mo.dphiddot_dx, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return at(v, xd, xdd).phiddot; }, x)),
            tol)
      << "dphiddot_dx vs d phiddot/dx";
  EXPECT_LT(rel_err(mo.dphiddot_dx,
                    fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
                      return Eigen::VectorXd(b.jacobian_matrix(v) * xdd + b.second_order_term(v, xd));
                    }, x)),
            tol)
      << "dphiddot_dx vs d(J xddot + second_order)/dx";
  EXPECT_LT(rel_err(mo.dphiddot_dxdot, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return at(x, v, xdd).phiddot; }, xd)),
            tol)
      << "dphiddot_dxdot vs d phiddot/dxdot";
  // Along the path p(t) = x + t ẋ + t²/2 ẍ: φ̇ = dφ/dt, φ̈ = d²φ/dt² = d/dt φ̇(p(t), ṗ(t)).
  auto p = [&](double t) { return Eigen::VectorXd(x + t * xd + 0.5 * t * t * xdd); };
  auto pd = [&](double t) { return Eigen::VectorXd(xd + t * xdd); };
  const double h1 = 1e-6, h2 = 1e-4;
  EXPECT_LT(rel_err(mo.phidot, (b.values(p(h1)) - b.values(p(-h1))) / (2 * h1)), tol) << "phidot vs d phi/dt";
  EXPECT_LT(rel_err(mo.phiddot, (at(p(h1), pd(h1), xdd).phidot - at(p(-h1), pd(-h1), xdd).phidot) / (2 * h1)), tol)
      << "phiddot vs d phidot/dt";
  EXPECT_LT(rel_err(mo.phiddot, (b.values(p(h2)) - 2 * b.values(x) + b.values(p(-h2))) / (h2 * h2)), 10 * tol)
      << "phiddot vs second differences of phi along the path";
  // A second call with outputs of the right size reuses their storage.
  const double* before[] = {mo.phi.data(), mo.phiddot.data(), mo.J.data(), mo.dphiddot_dx.data()};
  b.motion(p(0.1), pd(0.1), xdd, mo);
  const double* after[] = {mo.phi.data(), mo.phiddot.data(), mo.J.data(), mo.dphiddot_dx.data()};
  for (int i = 0; i < 4; ++i) EXPECT_EQ(before[i], after[i]) << "output " << i << " was reallocated";
  EXPECT_LT(rel_err(mo.phi, b.values(p(0.1))), 1e-13);
}

}  // namespace romopt::rom::testing
