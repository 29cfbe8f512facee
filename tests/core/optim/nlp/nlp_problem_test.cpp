// NlpProblem structural checks, the guarded evaluator, statuses and JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "romopt/optim/nlp_evaluator.h"
#include "romopt/optim/nlp_problem.h"
#include "romopt/optim/nlp_solver.h"

namespace romopt::optim {
namespace {

struct Tiny : NlpProblem {
  SparsityPattern jac, hess;
  double lb = 0, ub = 1;
  int mode = 0;  // 0 ok, 1 NaN objective, 2 throwing constraints, 3 false jacobian
  Tiny() {
    jac.add(0, 0), jac.add(0, 1);
    hess.add(0, 0), hess.add(1, 1);
  }
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  void bounds(VectorRef a, VectorRef b, VectorRef c, VectorRef d) const override {
    a.setConstant(lb), b.setConstant(ub), c.setConstant(-kNlpInfinity), d.setConstant(1);
  }
  bool objective(const ConstVectorRef& x, double& f) const override {
    f = mode == 1 ? std::nan("") : x.squaredNorm();
    return true;
  }
  bool gradient(const ConstVectorRef& x, VectorRef g) const override {
    g = 2 * x;
    return true;
  }
  bool constraints(const ConstVectorRef& x, VectorRef g) const override {
    if (mode == 2) throw std::runtime_error("model exploded");
    g[0] = x.sum();
    return true;
  }
  SparsityPattern jacobian_structure() const override { return jac; }
  bool jacobian(const ConstVectorRef&, VectorRef v) const override {
    v.setOnes();
    return mode != 3;
  }
  bool has_hessian() const override { return true; }
  SparsityPattern hessian_structure() const override { return hess; }
};

TEST(NlpProblem, CheckFindsStructuralProblems) {
  Tiny t;
  EXPECT_TRUE(check_problem(t).empty());
  t.jac.add(0, 0);
  auto v = check_problem(t);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].find("duplicate"), std::string::npos);
  t.jac.rows.pop_back(), t.jac.cols.pop_back();
  t.hess.add(0, 1);
  v = check_problem(t);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].find("above the diagonal"), std::string::npos);
  t.hess.rows.pop_back(), t.hess.cols.pop_back();
  t.lb = 2;
  v = check_problem(t);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NE(v[0].find("lower"), std::string::npos);
}

TEST(NlpProblem, InfiniteBounds) {
  EXPECT_FALSE(is_finite_bound(kNlpInfinity));
  EXPECT_FALSE(is_finite_bound(-1e20));
  EXPECT_TRUE(is_finite_bound(1e18));
}

TEST(NlpEvaluator, RecordsWhichEvaluationFailed) {
  Tiny t;
  const double x[2] = {0.1, 0.2};
  double f, g, jv[2];
  {
    t.mode = 1;
    NlpEvaluator ev(t);
    EXPECT_FALSE(ev.objective(x, f));
    EXPECT_EQ(ev.first_failure(), NlpEvaluation::kObjective);
    EXPECT_NE(ev.first_failure_message().find("NaN"), std::string::npos);
  }
  {
    t.mode = 2;
    NlpEvaluator ev(t);
    EXPECT_FALSE(ev.constraints(x, &g));
    EXPECT_EQ(ev.first_failure(), NlpEvaluation::kConstraints);
    EXPECT_NE(ev.first_failure_message().find("model exploded"), std::string::npos);
  }
  {
    t.mode = 3;
    NlpEvaluator ev(t);
    EXPECT_TRUE(ev.objective(x, f));
    EXPECT_FALSE(ev.jacobian(x, jv));
    EXPECT_EQ(ev.failures(), 1);
    EXPECT_EQ(ev.last_failure(), NlpEvaluation::kJacobian);
    ev.reset_failures();
    EXPECT_EQ(ev.failures(), 0);
  }
}

TEST(NlpResult, JsonAndStrings) {
  NlpResult r;
  r.status = NlpStatus::kEvaluationError;
  r.failed_evaluation = NlpEvaluation::kHessian;
  r.x = Eigen::VectorXd::Ones(2);
  const auto j = to_json(r);
  EXPECT_EQ(j["status"], "evaluation_error");
  EXPECT_EQ(j["failed_evaluation"], "hessian");
  EXPECT_EQ(j["x"].size(), 2u);
  EXPECT_STREQ(to_string(NlpStatus::kIterationLimit), "iteration_limit");
  EXPECT_STREQ(to_string(ProblemClass::kDegenerate), "degenerate");
  NlpStart s = NlpStart::from(r);
  EXPECT_EQ(s.x0.size(), 2);
  EXPECT_FALSE(s.has_duals());
}

}  // namespace
}  // namespace romopt::optim
