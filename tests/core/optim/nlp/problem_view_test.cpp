// Problem views: BestFeasiblePoint keeps the cheapest point within its tolerance of every
// constraint and bound among all the points the constraints were evaluated at.
#include <gtest/gtest.h>

#include "romopt/optim/problem_view.h"

namespace romopt::optim {
namespace {

/// min ‖x‖² s.t. x₀ + x₁ ≤ 1, x ∈ [0, 1]².
struct Box : NlpProblem {
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  void bounds(VectorRef a, VectorRef b, VectorRef c, VectorRef d) const override {
    a.setZero(), b.setOnes(), c.setConstant(-kNlpInfinity), d.setOnes();
  }
  bool objective(const ConstVectorRef& x, double& f) const override {
    f = x.squaredNorm();
    return true;
  }
  bool gradient(const ConstVectorRef& x, VectorRef g) const override {
    g = 2 * x;
    return true;
  }
  bool constraints(const ConstVectorRef& x, VectorRef g) const override {
    g[0] = x.sum();
    return true;
  }
  SparsityPattern jacobian_structure() const override {
    SparsityPattern p;
    p.add(0, 0), p.add(0, 1);
    return p;
  }
  bool jacobian(const ConstVectorRef&, VectorRef v) const override {
    v.setOnes();
    return true;
  }
};

TEST(BestFeasiblePoint, KeepsTheCheapestPointWithinItsTolerance) {
  Box box;
  BestFeasiblePoint view(box, 1e-3);
  EXPECT_FALSE(view.found());
  Eigen::VectorXd g(1);
  auto eval = [&](double a, double b) {
    const Eigen::Vector2d x(a, b);
    EXPECT_TRUE(view.constraints(x, g));
    EXPECT_DOUBLE_EQ(g[0], a + b);  // forwarded unchanged
  };
  eval(0.6, 0.6);  // the row violated by 0.2
  EXPECT_FALSE(view.found());
  eval(0.5, 0.5);  // feasible, f = 0.5
  ASSERT_TRUE(view.found());
  EXPECT_DOUBLE_EQ(view.objective(), 0.5);
  eval(0.9, 0.0);     // feasible but dearer
  eval(-0.1, 0.1);    // cheaper, a bound violated by 0.1
  eval(0.3, 0.3);     // feasible, the cheapest: kept
  eval(0.6, 0.4005);  // within the tolerance (5e-4), dearer
  eval(0.0, 0.0015);  // feasible and cheaper still: kept
  EXPECT_DOUBLE_EQ(view.x()[0], 0.0);
  EXPECT_DOUBLE_EQ(view.x()[1], 0.0015);
  eval(-0.002, 0.0);  // the bound violated by 2e-3 > 1e-3: not kept although cheaper
  EXPECT_DOUBLE_EQ(view.x()[1], 0.0015);
  EXPECT_DOUBLE_EQ(view.violation(), 0.0);
  eval(0.0006, 1.0);  // 6e-4 over the row: within the tolerance, dearer
  EXPECT_NEAR(view.objective(), 0.0015 * 0.0015, 1e-18);
}

}  // namespace
}  // namespace romopt::optim
