// projected_gradient: a small NLP solver plugin for bound-constrained problems, written as a user
// of the installed toolkit would write one (see docs/plugins.md).
//
// Method: projected gradient with Armijo backtracking along the projection arc,
//   x⁺ = P(x − α ∇f(x)),  P = clamp to [x_lb, x_ub],
// stopping when the projected-gradient step ‖P(x − ∇f) − x‖∞ < tol. At the solution the bound
// multipliers follow from stationarity ∇f + λ_x = 0 on the active bounds (λ_x > 0 at an upper,
// < 0 at a lower bound — the toolkit's convention). It claims only what it can do: problems
// without constraint rows (unconstrained or bounds), and failing evaluations reported as
// evaluation_error naming the evaluation. It passes the conformance problems it claims:
//   ROMOPT_CONFORMANCE_PLUGIN=$PWD/build/romopt_nlp_solver_projected_gradient.so test_nlp_conformance
#include <chrono>
#include <cmath>

#include "romopt/common/error.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/plugin/registrar.h"

namespace {

using romopt::optim::NlpResult;
using romopt::optim::NlpStatus;
using romopt::optim::ProblemClass;

class ProjectedGradient : public romopt::optim::NlpSolver {
 public:
  explicit ProjectedGradient(const romopt::plugin::Options& o)
      : tol_(o.get<double>("tol")), max_iter_(o.get<int>("max_iter")) {}

  std::string name() const override { return "projected_gradient"; }
  std::vector<ProblemClass> supported_classes() const override {
    return {ProblemClass::kUnconstrained, ProblemClass::kBounds, ProblemClass::kEvaluationErrors};
  }

  NlpResult solve(const romopt::optim::NlpProblem& p, const romopt::optim::NlpStart& start) override {
    const auto t0 = std::chrono::steady_clock::now();
    NlpResult r;
    r.details = {{"solver", name()}};
    const int n = p.num_variables();
    if (start.x0.size() != n)
      throw romopt::InputError("projected_gradient: start.x0 has " + std::to_string(start.x0.size()) +
                               " entries, the problem has n = " + std::to_string(n));
    r.x = start.x0;
    const auto issues = romopt::optim::check_problem(p);
    if (!issues.empty() || p.num_constraints() != 0) {
      r.status = NlpStatus::kInvalidProblem;
      r.message = !issues.empty() ? "invalid problem: " + issues.front()
                                  : "projected_gradient handles bounds only; the problem has constraint rows";
      return r;
    }
    romopt::optim::NlpBounds b(p);
    auto project = [&](Eigen::VectorXd x) { return x.cwiseMax(b.x_lb).cwiseMin(b.x_ub); };
    Eigen::VectorXd x = project(start.x0), grad(n);
    double f = 0;
    // Evaluations may return false, throw or give NaN: all are failures.
    auto eval = [&](const Eigen::VectorXd& z, double& fz) {
      try {
        return p.objective(z, fz) && std::isfinite(fz);
      } catch (...) {
        return false;
      }
    };
    auto eval_grad = [&](const Eigen::VectorXd& z, Eigen::VectorXd& gz) {
      try {
        return p.gradient(z, gz) && gz.allFinite();
      } catch (...) {
        return false;
      }
    };
    auto failed = [&](romopt::optim::NlpEvaluation e) {
      r.status = NlpStatus::kEvaluationError;
      r.failed_evaluation = e;
      r.message = std::string("evaluation error: ") + romopt::optim::to_string(e) + " failed";
      r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return r;
    };
    if (!eval(x, f)) return failed(romopt::optim::NlpEvaluation::kObjective);
    if (!eval_grad(x, grad)) return failed(romopt::optim::NlpEvaluation::kGradient);
    double alpha = 1.0;
    int it = 0;
    r.status = NlpStatus::kIterationLimit;
    for (; it < max_iter_; ++it) {
      if ((project(x - grad) - x).lpNorm<Eigen::Infinity>() < tol_) {
        r.status = NlpStatus::kSolved;
        break;
      }
      // Armijo backtracking on the projection arc; the step grows again after a success.
      alpha = std::min(1e3, alpha * 2.0);
      Eigen::VectorXd xn;
      double fn = 0;
      bool accepted = false;
      for (int k = 0; k < 60 && !accepted; ++k, alpha *= 0.5) {
        xn = project(x - alpha * grad);
        accepted = eval(xn, fn) && fn <= f + 1e-4 * grad.dot(xn - x);
      }
      if (!accepted) {
        r.status = NlpStatus::kFailed;
        r.message = "line search failed";
        break;
      }
      x = xn;
      f = fn;
      if (!eval_grad(x, grad)) {
        r.status = NlpStatus::kEvaluationError;
        r.failed_evaluation = romopt::optim::NlpEvaluation::kGradient;
        r.message = "gradient failed";
        break;
      }
      if (!p.on_iteration({it, f, 0.0, (project(x - grad) - x).lpNorm<Eigen::Infinity>()})) {
        r.status = NlpStatus::kUserStop;
        break;
      }
    }
    r.x = x;
    r.f = f;
    r.g.resize(0);
    r.lambda_g.resize(0);
    r.lambda_x = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < n; ++j) {
      const bool at_lb = std::isfinite(b.x_lb(j)) && x(j) <= b.x_lb(j) + 1e-12 && grad(j) > 0;
      const bool at_ub = std::isfinite(b.x_ub(j)) && x(j) >= b.x_ub(j) - 1e-12 && grad(j) < 0;
      if (at_lb || at_ub) r.lambda_x(j) = -grad(j);
    }
    r.iterations = it;
    r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.message.empty()) r.message = romopt::optim::to_string(r.status);
    return r;
  }

 private:
  double tol_;
  int max_iter_;
};

void register_projected_gradient(romopt::plugin::Registrar& r) {
  using romopt::plugin::OptionType;
  r.add<romopt::optim::NlpSolver>(
      {.description = "projected gradient with Armijo backtracking (bound-constrained problems)",
       .options = {{"tol", OptionType::kNumber, 1e-9, "stop when the projected-gradient step is below this"},
                   {"max_iter", OptionType::kInt, 100000, "iteration limit"}},
       .open_options = false,
       .check_options = {},
       .create = [](const romopt::plugin::Options& o) { return std::make_unique<ProjectedGradient>(o); }});
}

}  // namespace

ROMOPT_PLUGIN("projected_gradient", "nlp_solver", "1.0.0", register_projected_gradient)
