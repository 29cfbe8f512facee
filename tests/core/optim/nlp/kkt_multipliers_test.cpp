// KKT multiplier recovery on hand-made data: signs, inactive rows, sign correction, rank
// deficiency (minimum-norm), equalities.
#include <gtest/gtest.h>

#include "romopt/optim/kkt_multipliers.h"

namespace romopt::optim {
namespace {

using Eigen::VectorXd;

NlpBounds bounds(int n, int m) {
  struct P : NlpProblem {
    int n, m;
    P(int n_, int m_) : n(n_), m(m_) {}
    int num_variables() const override { return n; }
    int num_constraints() const override { return m; }
    void bounds(VectorRef a, VectorRef b, VectorRef c, VectorRef d) const override {
      a.setConstant(-kNlpInfinity), b.setConstant(kNlpInfinity);
      c.setConstant(-kNlpInfinity), d.setConstant(kNlpInfinity);
    }
    bool objective(const ConstVectorRef&, double&) const override { return true; }
    bool gradient(const ConstVectorRef&, VectorRef) const override { return true; }
    bool constraints(const ConstVectorRef&, VectorRef) const override { return true; }
    SparsityPattern jacobian_structure() const override { return {}; }
    bool jacobian(const ConstVectorRef&, VectorRef) const override { return true; }
  } p(n, m);
  return NlpBounds(p);
}

TEST(KktMultipliers, UpperLowerAndInactive) {
  // n = 2, rows: g0 = x0 ≤ 1 (active), g1 = x1 ≥ 0 (active), g2 = x0 + x1 ≤ 5 (inactive).
  NlpBounds b = bounds(2, 3);
  b.g_ub[0] = 1, b.g_lb[1] = 0, b.g_ub[2] = 5;
  SparsityPattern J;
  J.add(0, 0), J.add(1, 1), J.add(2, 0), J.add(2, 1);
  const VectorXd jv = VectorXd::Ones(4);
  const VectorXd x = (VectorXd(2) << 1, 0).finished();
  const VectorXd g = (VectorXd(3) << 1, 0, 1).finished();
  const VectorXd grad = (VectorXd(2) << -2, 3).finished();  // pushes x0 up, x1 down
  const KktMultipliers k = recover_kkt_multipliers(x, grad, g, J, jv, b);
  ASSERT_TRUE(k.ok) << k.message;
  EXPECT_NEAR(k.lambda_g[0], 2.0, 1e-12);   // upper active: > 0
  EXPECT_NEAR(k.lambda_g[1], -3.0, 1e-12);  // lower active: < 0
  EXPECT_EQ(k.lambda_g[2], 0.0);
  EXPECT_LE(k.stationarity, 1e-12);
  EXPECT_EQ(k.active_constraints, 2);
}

TEST(KktMultipliers, WrongSignIsDropped) {
  // x0 ≤ 1 active but the gradient pulls x0 down (interior optimum in x0 would need λ < 0):
  // the row is dropped; stationarity cannot hold then (x is not optimal), λ stays 0.
  NlpBounds b = bounds(1, 1);
  b.g_ub[0] = 1;
  SparsityPattern J;
  J.add(0, 0);
  const KktMultipliers k = recover_kkt_multipliers(VectorXd::Ones(1), VectorXd::Ones(1),
                                                   VectorXd::Ones(1), J, VectorXd::Ones(1), b);
  EXPECT_EQ(k.lambda_g[0], 0.0);
  EXPECT_EQ(k.drops, 1);
  EXPECT_NEAR(k.stationarity, 1.0, 1e-12);
}

TEST(KktMultipliers, BoundsAreEliminatedExactly) {
  NlpBounds b = bounds(3, 1);
  b.x_lb[0] = 0;                 // x0 at its lower bound
  b.x_ub[2] = 2;                 // x2 at its upper bound
  b.g_lb[0] = b.g_ub[0] = 1;     // equality x0 + x1 + x2 = ... (value irrelevant)
  SparsityPattern J;
  for (int j = 0; j < 3; ++j) J.add(0, j);
  const VectorXd x = (VectorXd(3) << 0, -1, 2).finished();
  const VectorXd g = (VectorXd(1) << 1).finished();
  const VectorXd grad = (VectorXd(3) << 5, -0.5, -4).finished();
  const KktMultipliers k = recover_kkt_multipliers(x, grad, g, J, VectorXd::Ones(3), b);
  ASSERT_TRUE(k.ok);
  EXPECT_NEAR(k.lambda_g[0], 0.5, 1e-12);       // from the free variable x1
  EXPECT_NEAR(k.lambda_x[0], -5.5, 1e-12);      // lower bound: < 0
  EXPECT_NEAR(k.lambda_x[2], 3.5, 1e-12);       // upper bound: > 0
  EXPECT_EQ(k.lambda_x[1], 0.0);
  EXPECT_LE(k.stationarity, 1e-12);
}

TEST(KktMultipliers, RankDeficientGivesMinimumNorm) {
  // Two identical equality rows x0 = 1: any λ0 + λ1 = −∂f works; min-norm splits evenly.
  NlpBounds b = bounds(2, 2);
  b.g_lb.setOnes(), b.g_ub.setOnes();
  SparsityPattern J;
  J.add(0, 0), J.add(1, 0);
  const VectorXd x = (VectorXd(2) << 1, 0).finished();
  const VectorXd grad = (VectorXd(2) << 4, 0).finished();
  const KktMultipliers k = recover_kkt_multipliers(x, grad, VectorXd::Ones(2), J, VectorXd::Ones(2), b);
  ASSERT_TRUE(k.ok) << k.message;
  EXPECT_NEAR(k.lambda_g[0], -2.0, 1e-10);
  EXPECT_NEAR(k.lambda_g[1], -2.0, 1e-10);
  EXPECT_LE(k.stationarity, 1e-10);
}

TEST(KktMultipliers, Stationarity) {
  SparsityPattern J;
  J.add(0, 1);
  EXPECT_NEAR(kkt_stationarity((VectorXd(2) << 1, 2).finished(), J, VectorXd::Constant(1, 2.0),
                               VectorXd::Constant(1, -1.0), (VectorXd(2) << -1, 0).finished()),
              0.0, 1e-15);
}

}  // namespace
}  // namespace romopt::optim
