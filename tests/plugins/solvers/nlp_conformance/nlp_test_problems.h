#pragma once
// Test problems with published optima and multipliers for the NLP conformance suite (and the
// NLP benchmark). Multipliers follow romopt/optim/nlp_problem.h:
//   ∇f(x*) + J(x*)ᵀ λ_g + λ_x = 0, λ > 0 at an active upper side, < 0 at an active lower side.
// Small problems are written densely (value functions return dense matrices); their declared
// patterns are structural supersets (dense Jacobian, lower-triangle Hessian).
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "romopt/optim/nlp_problem.h"
#include "romopt/optim/nlp_solver.h"

namespace romopt::optim::testing {

enum class Expect { kOptimal, kInfeasible, kEvaluationError };

struct TestProblem {
  std::string name;
  std::string source;  ///< where the optimum is published / how it was derived
  std::vector<ProblemClass> classes;
  int n = 0, m = 0;
  Eigen::VectorXd x_lb, x_ub, g_lb, g_ub, x0;
  std::function<double(const Eigen::VectorXd&)> f;
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> grad;
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> g;     ///< m
  std::function<Eigen::MatrixXd(const Eigen::VectorXd&)> jac;   ///< m × n dense
  /// Dense n × n of σ∇²f + Σλ_i∇²g_i (symmetric).
  std::function<Eigen::MatrixXd(const Eigen::VectorXd&, double, const Eigen::VectorXd&)> hess;
  Expect expect = Expect::kOptimal;
  NlpEvaluation failing = NlpEvaluation::kNone;  ///< for kEvaluationError
  // Known solution (kOptimal only).
  Eigen::VectorXd x_star, lambda_g_star, lambda_x_star;
  double f_star = 0.0;
};

/// The solvable problems with known optima (at least 10).
const std::vector<TestProblem>& optimal_problems();
/// Failure cases: an infeasible problem and evaluations failing by NaN, false and throw.
const std::vector<TestProblem>& failure_problems();
/// One problem by name from either list (aborts if unknown).
const TestProblem& problem(const std::string& name);

/// A TestProblem as an NlpProblem. `hessian` false hides the Hessian (quasi-Newton path).
/// With `fail_mode` a problem of Expect::kEvaluationError fails its `failing` evaluation by
/// returning NaN (0), returning false (1) or throwing (2).
class TestNlp : public NlpProblem {
 public:
  explicit TestNlp(const TestProblem& p, bool hessian = true, int fail_mode = 0);
  int num_variables() const override { return p_.n; }
  int num_constraints() const override { return p_.m; }
  void bounds(VectorRef x_lb, VectorRef x_ub, VectorRef g_lb, VectorRef g_ub) const override;
  bool objective(const ConstVectorRef& x, double& f) const override;
  bool gradient(const ConstVectorRef& x, VectorRef grad) const override;
  bool constraints(const ConstVectorRef& x, VectorRef g) const override;
  SparsityPattern jacobian_structure() const override;
  bool jacobian(const ConstVectorRef& x, VectorRef values) const override;
  bool has_hessian() const override { return hessian_ && static_cast<bool>(p_.hess); }
  SparsityPattern hessian_structure() const override;
  bool hessian(const ConstVectorRef& x, double sigma, const ConstVectorRef& lambda,
               VectorRef values) const override;
  bool on_iteration(const NlpIteration& it) const override;
  std::string name() const override { return p_.name; }

  /// Stop (return false from on_iteration) after this many iterations; -1: never.
  void stop_after(int iterations) { stop_after_ = iterations; }
  int callbacks() const { return callbacks_; }

 private:
  bool failing(NlpEvaluation e, double* out, int size) const;
  const TestProblem& p_;
  bool hessian_;
  int fail_mode_;
  int stop_after_ = -1;
  mutable int callbacks_ = 0;
};

/// Lukšan–Vlček problem 5.1 (chained Rosenbrock with trigonometric-exponential equality
/// constraints; Ipopt's LuksanVlcek1), n variables, n − 2 equalities, sparse patterns, exact
/// Hessian. x0_i = −1.2 (odd i, 1-based) / 1.0.
class LuksanVlcek1 : public NlpProblem {
 public:
  explicit LuksanVlcek1(int n) : n_(n) {}
  int num_variables() const override { return n_; }
  int num_constraints() const override { return n_ - 2; }
  void bounds(VectorRef x_lb, VectorRef x_ub, VectorRef g_lb, VectorRef g_ub) const override;
  bool objective(const ConstVectorRef& x, double& f) const override;
  bool gradient(const ConstVectorRef& x, VectorRef grad) const override;
  bool constraints(const ConstVectorRef& x, VectorRef g) const override;
  SparsityPattern jacobian_structure() const override;
  bool jacobian(const ConstVectorRef& x, VectorRef values) const override;
  bool has_hessian() const override { return true; }
  SparsityPattern hessian_structure() const override;
  bool hessian(const ConstVectorRef& x, double sigma, const ConstVectorRef& lambda,
               VectorRef values) const override;
  std::string name() const override { return "luksan_vlcek1_" + std::to_string(n_); }
  Eigen::VectorXd x0() const;

 private:
  int n_;
};

}  // namespace romopt::optim::testing
