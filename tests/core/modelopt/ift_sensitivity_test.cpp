// The implicit-function-theorem sensitivity on a problem solved by hand: the projection of
// a(t) = (t, 2, 0.5) onto the unit circle in (x0, x1) with x2 ≤ 0.2 (an active bound) and an
// inactive inequality row:
//   x*(t) = (t/r, 2/r, 0.2), r = √(t² + 4);  dx/dt = (4/r³, −2t/r³, 0);  dJ*/dt = t(r − 1)/r.
#include <gtest/gtest.h>

#include <cmath>

#include "romopt/modelopt/ift_sensitivity.h"

namespace {

using namespace romopt::optim;
using romopt::modelopt::IftOptions;
using romopt::modelopt::IftSensitivity;

struct Projection : NlpProblem {
  double t = 1.5;
  bool exact_hessian = true;
  bool duplicate_row = false;  // adds 2(x0² + x1²) = 2: linearly dependent active rows
  int num_variables() const override { return 3; }
  int num_constraints() const override { return duplicate_row ? 3 : 2; }
  void bounds(VectorRef xl, VectorRef xu, VectorRef gl, VectorRef gu) const override {
    xl.setConstant(-kNlpInfinity);
    xu.setConstant(kNlpInfinity);
    xu[2] = 0.2;
    gl[0] = gu[0] = 1;
    gl[1] = -kNlpInfinity, gu[1] = 10;
    if (duplicate_row) gl[2] = gu[2] = 2;
  }
  Eigen::Vector3d a() const { return {t, 2, 0.5}; }
  bool objective(const ConstVectorRef& x, double& f) const override {
    f = 0.5 * (x - a()).squaredNorm();
    return true;
  }
  bool gradient(const ConstVectorRef& x, VectorRef g) const override {
    g = x - a();
    return true;
  }
  bool constraints(const ConstVectorRef& x, VectorRef g) const override {
    g[0] = x[0] * x[0] + x[1] * x[1];
    g[1] = x.sum();
    if (duplicate_row) g[2] = 2 * g[0];
    return true;
  }
  SparsityPattern jacobian_structure() const override {
    SparsityPattern s;
    s.add(0, 0), s.add(0, 1), s.add(1, 0), s.add(1, 1), s.add(1, 2);
    if (duplicate_row) s.add(2, 0), s.add(2, 1);
    return s;
  }
  bool jacobian(const ConstVectorRef& x, VectorRef v) const override {
    v[0] = 2 * x[0], v[1] = 2 * x[1], v[2] = v[3] = v[4] = 1;
    if (duplicate_row) v[5] = 4 * x[0], v[6] = 4 * x[1];
    return true;
  }
  bool has_hessian() const override { return exact_hessian; }
  SparsityPattern hessian_structure() const override {
    SparsityPattern s;
    s.add(0, 0), s.add(1, 1), s.add(2, 2);
    return s;
  }
  bool hessian(const ConstVectorRef&, double sigma, const ConstVectorRef& l, VectorRef v) const override {
    const double c = 2 * l[0] + (duplicate_row ? 4 * l[2] : 0.0);
    v[0] = v[1] = sigma + c;
    v[2] = sigma;
    return true;
  }
  // the solution and its multipliers (λ split evenly over a duplicated row)
  double r() const { return std::sqrt(t * t + 4); }
  Eigen::VectorXd x_star() const { return Eigen::Vector3d(t / r(), 2 / r(), 0.2); }
  Eigen::VectorXd lambda_g() const {
    Eigen::VectorXd l = Eigen::VectorXd::Zero(num_constraints());
    if (duplicate_row) l[0] = (r() - 1) / 4, l[2] = (r() - 1) / 8;
    else l[0] = (r() - 1) / 2;
    return l;
  }
  Eigen::VectorXd lambda_x() const { return Eigen::Vector3d(0, 0, 0.3); }
};

void check(const Projection& p) {
  IftSensitivity ift(p, p.x_star(), p.lambda_g(), p.lambda_x());
  ASSERT_TRUE(ift.ok()) << ift.message();
  const auto& info = ift.info();
  EXPECT_EQ(info.hessian, p.exact_hessian ? "exact" : "finite differences");
  EXPECT_TRUE(ift.row_active(0));
  EXPECT_FALSE(ift.row_active(1));
  EXPECT_TRUE(ift.bound_active(2));
  EXPECT_FALSE(ift.bound_active(0));
  EXPECT_EQ(info.free_variables, 2);
  EXPECT_EQ(info.active_bounds, 1);
  EXPECT_EQ(info.active_inequalities, 0);
  EXPECT_EQ(info.kkt_size, 2 + info.active_rows);
  EXPECT_EQ(info.kkt_rank, p.duplicate_row ? info.kkt_size - 1 : info.kkt_size);
  // t enters only the objective: ∂(∇ₓL)/∂t = ∂∇f/∂t = (−1, 0, 0), ∂g/∂t = 0, ∂f/∂t = t − x0
  double residual = 1;
  const Eigen::VectorXd dx = ift.solve(Eigen::Vector3d(-1, 0, 0), Eigen::VectorXd::Zero(p.num_constraints()), &residual);
  ASSERT_EQ(dx.size(), 3);
  const double r = p.r(), t = p.t;
  const Eigen::Vector3d dx_exact(4 / (r * r * r), -2 * t / (r * r * r), 0);
  const double tol = p.exact_hessian ? 1e-12 : 1e-8;
  EXPECT_LT((dx - dx_exact).norm(), tol) << dx.transpose() << " vs " << dx_exact.transpose();
  EXPECT_LT(residual, tol);
  Eigen::VectorXd grad(3);
  p.gradient(p.x_star(), grad);
  const double dJ = grad.dot(dx) + (t - p.x_star()[0]);
  EXPECT_NEAR(dJ, t * (r - 1) / r, tol);
}

TEST(IftSensitivity, ExactHessian) { check(Projection{}); }

TEST(IftSensitivity, FiniteDifferenceHessian) {
  Projection p;
  p.exact_hessian = false;
  check(p);
}

TEST(IftSensitivity, LinearlyDependentActiveRowsShowAsRankDeficiency) {
  Projection p;
  p.duplicate_row = true;
  check(p);
}

TEST(IftSensitivity, ConstraintParameter) {
  // a parameter s in the constraint instead: x0² + x1² − s = 1 (radius √(1 + s)); at s = 0,
  // ∂g0/∂s = −1 and ∂(∇ₓL)/∂s = 0 (the Jacobian does not depend on s)
  Projection p;
  IftSensitivity ift(p, p.x_star(), p.lambda_g(), p.lambda_x());
  ASSERT_TRUE(ift.ok());
  Eigen::VectorXd dg = Eigen::VectorXd::Zero(2);
  dg[0] = -1;
  const Eigen::VectorXd dx = ift.solve(Eigen::VectorXd::Zero(3), dg);
  // x*(s) = √(1+s)·(t, 2)/r: dx/ds at 0 = (t, 2)/(2r)
  EXPECT_NEAR(dx[0], p.t / (2 * p.r()), 1e-12);
  EXPECT_NEAR(dx[1], 2 / (2 * p.r()), 1e-12);
  EXPECT_EQ(dx[2], 0.0);
}

}  // namespace
