// The "nlopt" plugin: NLopt's gradient-based local algorithms behind romopt::optim::NlpSolver.
//   algorithm = "slsqp"  (default; equalities, inequalities, bounds)
//             | "auglag" (augmented Lagrangian, LBFGS inner solver; equalities, inequalities)
//             | "mma" | "ccsaq" (Svanberg's MMA / CCSA; inequalities and bounds only)
// NLopt reports no multipliers: λ_g and λ_x are recovered from the KKT stationarity conditions
// at the solution (core's recover_kkt_multipliers, sparse least squares with SuiteSparseQR) and
// details.multipliers = "recovered".
#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "romopt/common/error.h"
#include "romopt/optim/kkt_multipliers.h"
#include "romopt/optim/nlp_evaluator.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace romopt::plugins::nlopt_solver {
namespace {

using namespace romopt::optim;
using romopt::plugin::OptionType;
using Clock = std::chrono::steady_clock;

const char* result_name(nlopt_result r) {
  switch (r) {
    case NLOPT_FAILURE: return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS: return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY: return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED: return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP: return "NLOPT_FORCED_STOP";
    case NLOPT_SUCCESS: return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: return "NLOPT_?";
  }
}

/// One solve: evaluation with a one-point cache of g and J (NLopt asks for the equality and the
/// inequality constraints separately at the same x).
class Run {
 public:
  Run(const NlpProblem& p, const NlpBounds& b) : ev(p), bounds(b), pattern(p.jacobian_structure()) {
    const int m = ev.m();
    for (int i = 0; i < m; ++i) {
      const bool fl = is_finite_bound(b.g_lb[i]), fu = is_finite_bound(b.g_ub[i]);
      if (fl && fu && b.g_lb[i] == b.g_ub[i]) {
        eq.push_back(i);
      } else {
        if (fu) ineq.push_back({i, +1});
        if (fl) ineq.push_back({i, -1});
      }
    }
    g.resize(m);
    jv.resize(ev.jac_nnz());
  }

  bool at(const double* x, bool need_jac) {
    const int n = ev.n();
    const bool same = have_g && std::equal(x, x + n, cx.begin());
    if (!same) {
      cx.assign(x, x + n);
      have_g = have_j = false;
      if (!ev.constraints(x, g.data())) return fail();
      have_g = true;
      inf_pr = max_violation_g();
    }
    if (need_jac && !have_j) {
      if (!ev.jacobian(x, jv.data())) return fail();
      have_j = true;
    }
    return true;
  }
  double max_violation_g() const {
    double v = 0;
    for (int i = 0; i < g.size(); ++i) {
      if (is_finite_bound(bounds.g_lb[i])) v = std::max(v, bounds.g_lb[i] - g[i]);
      if (is_finite_bound(bounds.g_ub[i])) v = std::max(v, g[i] - bounds.g_ub[i]);
    }
    return v;
  }
  bool fail() {
    eval_error = true;
    nlopt_force_stop(opt);
    return false;
  }
  /// Writes row `row` of J scaled by `sign` into grad[out_row * n ...].
  void jac_row(int row, double sign, double* grad, int out_row) const {
    const int n = ev.n();
    std::fill(grad + out_row * n, grad + (out_row + 1) * n, 0.0);
    for (int k = 0; k < pattern.nnz(); ++k)
      if (pattern.rows[k] == row) grad[out_row * n + pattern.cols[k]] += sign * jv[k];
  }

  NlpEvaluator ev;
  const NlpBounds& bounds;
  SparsityPattern pattern;
  std::vector<int> eq;
  std::vector<std::pair<int, int>> ineq;  // (row, +1: g − ub ≤ 0 | −1: lb − g ≤ 0)
  Eigen::VectorXd g, jv;
  std::vector<double> cx;
  bool have_g = false, have_j = false;
  double inf_pr = 0;
  nlopt_opt opt = nullptr;
  bool eval_error = false, user_stop = false, timed_out = false;
  int evaluations = 0;
  Clock::time_point deadline;
  bool has_deadline = false;
};

double objective_cb(unsigned, const double* x, double* grad, void* data) {
  auto* r = static_cast<Run*>(data);
  double f = 0;
  if (!r->ev.objective(x, f)) {
    r->fail();
    return HUGE_VAL;
  }
  if (grad && !r->ev.gradient(x, grad)) {
    r->fail();
    return HUGE_VAL;
  }
  ++r->evaluations;
  if (r->has_deadline && Clock::now() > r->deadline) {
    r->timed_out = true;
    nlopt_force_stop(r->opt);
  }
  bool go = true;
  try {
    go = r->ev.problem().on_iteration({r->evaluations, f, r->inf_pr,
                                       std::numeric_limits<double>::quiet_NaN()});
  } catch (...) {
    go = false;
  }
  if (!go) {
    r->user_stop = true;
    nlopt_force_stop(r->opt);
  }
  return f;
}

void eq_cb(unsigned, double* result, unsigned, const double* x, double* grad, void* data) {
  auto* r = static_cast<Run*>(data);
  if (!r->at(x, grad != nullptr)) {
    std::fill(result, result + r->eq.size(), 0.0);
    return;
  }
  for (std::size_t k = 0; k < r->eq.size(); ++k) {
    const int i = r->eq[k];
    result[k] = r->g[i] - r->bounds.g_lb[i];
    if (grad) r->jac_row(i, 1.0, grad, static_cast<int>(k));
  }
}

void ineq_cb(unsigned, double* result, unsigned, const double* x, double* grad, void* data) {
  auto* r = static_cast<Run*>(data);
  if (!r->at(x, grad != nullptr)) {
    std::fill(result, result + r->ineq.size(), 0.0);
    return;
  }
  for (std::size_t k = 0; k < r->ineq.size(); ++k) {
    const auto [i, s] = r->ineq[k];
    result[k] = s > 0 ? r->g[i] - r->bounds.g_ub[i] : r->bounds.g_lb[i] - r->g[i];
    if (grad) r->jac_row(i, s, grad, static_cast<int>(k));
  }
}

class NloptSolver : public NlpSolver {
 public:
  explicit NloptSolver(const romopt::plugin::Options& o) : o_(o.json()) {
    alg_ = o_.at("algorithm").get<std::string>();
  }
  std::string name() const override { return "nlopt(" + alg_ + ")"; }
  bool equalities() const { return alg_ == "slsqp" || alg_ == "auglag"; }

  std::vector<ProblemClass> supported_classes() const override {
    std::vector<ProblemClass> c = {ProblemClass::kUnconstrained, ProblemClass::kBounds,
                                   ProblemClass::kInequalities, ProblemClass::kDegenerate,
                                   ProblemClass::kEvaluationErrors, ProblemClass::kInfeasible};
    if (equalities()) c.push_back(ProblemClass::kEqualities);
    return c;
  }

  NlpResult solve(const NlpProblem& problem, const NlpStart& start) override {
    const auto t0 = Clock::now();
    NlpResult r;
    r.details["solver"] = "nlopt";
    r.details["algorithm"] = alg_;
    const int n = problem.num_variables(), m = problem.num_constraints();
    if (start.x0.size() != n)
      throw InputError(name() + ": start.x0 has " + std::to_string(start.x0.size()) +
                       " entries, the problem '" + problem.name() + "' has n = " +
                       std::to_string(n));
    auto finish = [&]() {
      r.wall_time = std::chrono::duration<double>(Clock::now() - t0).count();
      return r;
    };
    r.x = start.x0;
    r.g = Eigen::VectorXd::Zero(m);
    r.lambda_g = Eigen::VectorXd::Zero(m);
    r.lambda_x = Eigen::VectorXd::Zero(n);
    const auto issues = check_problem(problem);
    if (!issues.empty()) {
      r.status = NlpStatus::kInvalidProblem;
      r.message = "invalid problem '" + problem.name() + "': " + issues.front();
      return finish();
    }
    const NlpBounds b(problem);
    Run run(problem, b);
    if (!run.eq.empty() && !equalities()) {
      r.status = NlpStatus::kInvalidProblem;
      r.message = name() + " does not handle equality constraints (" +
                  std::to_string(run.eq.size()) + " rows); use algorithm slsqp or auglag";
      return finish();
    }
    nlopt_algorithm a = alg_ == "slsqp"   ? NLOPT_LD_SLSQP
                        : alg_ == "auglag" ? NLOPT_AUGLAG
                        : alg_ == "mma"    ? NLOPT_LD_MMA
                                           : NLOPT_LD_CCSAQ;
    nlopt_opt opt = nlopt_create(a, n);
    nlopt_opt local = nullptr;
    run.opt = opt;
    std::vector<double> lb(n), ub(n), x(n);
    for (int j = 0; j < n; ++j) {
      lb[j] = is_finite_bound(b.x_lb[j]) ? b.x_lb[j] : -HUGE_VAL;
      ub[j] = is_finite_bound(b.x_ub[j]) ? b.x_ub[j] : HUGE_VAL;
      x[j] = std::clamp(start.x0[j], lb[j], ub[j]);
    }
    nlopt_set_lower_bounds(opt, lb.data());
    nlopt_set_upper_bounds(opt, ub.data());
    nlopt_set_min_objective(opt, objective_cb, &run);
    const double ctol = o_.at("constraint_tol").get<double>();
    if (!run.eq.empty()) {
      std::vector<double> tol(run.eq.size(), ctol);
      nlopt_add_equality_mconstraint(opt, run.eq.size(), eq_cb, &run, tol.data());
    }
    if (!run.ineq.empty()) {
      std::vector<double> tol(run.ineq.size(), ctol);
      nlopt_add_inequality_mconstraint(opt, run.ineq.size(), ineq_cb, &run, tol.data());
    }
    nlopt_set_xtol_rel(opt, o_.at("xtol_rel").get<double>());
    nlopt_set_ftol_rel(opt, o_.at("ftol_rel").get<double>());
    nlopt_set_maxeval(opt, o_.at("maxeval").get<int>());
    const double tl = optim::effective_time_limit(o_.at("time_limit").get<double>(), start);
    if (tl > 0) {
      nlopt_set_maxtime(opt, tl);
      run.has_deadline = true;
      run.deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(tl));
    }
    if (alg_ == "auglag") {
      local = nlopt_create(NLOPT_LD_LBFGS, n);
      nlopt_set_xtol_rel(local, o_.at("local_xtol_rel").get<double>());
      nlopt_set_ftol_rel(local, o_.at("local_ftol_rel").get<double>());
      nlopt_set_maxeval(local, o_.at("maxeval").get<int>());
      nlopt_set_local_optimizer(opt, local);
    }
    double fmin = 0;
    const nlopt_result res = nlopt_optimize(opt, x.data(), &fmin);
    r.details["native_status"] = result_name(res);
    r.iterations = run.evaluations;
    r.details["evaluations"] = run.evaluations;
    r.details["evaluation_failures"] = run.ev.failures();
    nlopt_destroy(opt);
    if (local) nlopt_destroy(local);

    r.x = Eigen::Map<Eigen::VectorXd>(x.data(), n);
    if (run.eval_error) {
      r.status = NlpStatus::kEvaluationError;
      r.failed_evaluation = run.ev.last_failure();
      r.message = "evaluation error: " + run.ev.last_failure_message();
      return finish();
    }
    NlpEvaluator post(problem);
    double f = fmin;
    if (!post.objective(r.x.data(), f) || !post.constraints(r.x.data(), r.g.data())) {
      r.status = NlpStatus::kEvaluationError;
      r.failed_evaluation = post.last_failure();
      r.message = "evaluation error at the final point: " + post.last_failure_message();
      return finish();
    }
    r.f = f;
    const double viol = max_violation(b, r.x, r.g);
    r.details["max_violation"] = viol;
    const bool feasible = viol <= o_.at("feasibility_tol").get<double>();
    KktRecoveryOptions ko;
    ko.active_tol = o_.at("active_tol").get<double>();
    const KktMultipliers k = recover_kkt_multipliers(problem, r.x, ko);
    r.lambda_g = k.lambda_g;
    r.lambda_x = k.lambda_x;
    r.details["multipliers"] = "recovered";
    r.details["kkt_stationarity"] = k.stationarity;
    r.details["kkt_active_constraints"] = k.active_constraints;
    r.details["kkt_active_bounds"] = k.active_bounds;
    if (!k.ok) r.details["kkt_message"] = k.message;
    // NLopt's AUGLAG and SLSQP often end with FAILURE / ROUNDOFF_LIMITED at a good point: accept
    // a feasible point whose recovered multipliers satisfy stationarity to kkt_tol.
    const bool kkt = k.ok && k.stationarity <= o_.at("kkt_tol").get<double>();
    r.message = result_name(res);
    switch (res) {
      case NLOPT_SUCCESS:
      case NLOPT_STOPVAL_REACHED:
      case NLOPT_FTOL_REACHED:
      case NLOPT_XTOL_REACHED: r.status = feasible ? NlpStatus::kSolved : NlpStatus::kInfeasible; break;
      case NLOPT_ROUNDOFF_LIMITED:
      case NLOPT_FAILURE:
        r.status = !feasible ? NlpStatus::kInfeasible : kkt ? NlpStatus::kAcceptable : NlpStatus::kFailed;
        break;
      case NLOPT_MAXEVAL_REACHED: r.status = NlpStatus::kIterationLimit; break;
      case NLOPT_MAXTIME_REACHED: r.status = NlpStatus::kTimeLimit; break;
      case NLOPT_FORCED_STOP:
        r.status = run.timed_out ? NlpStatus::kTimeLimit
                                 : run.user_stop ? NlpStatus::kUserStop : NlpStatus::kFailed;
        break;
      case NLOPT_INVALID_ARGS: r.status = NlpStatus::kInvalidProblem; break;
      default: r.status = NlpStatus::kFailed; break;
    }
    if (r.status == NlpStatus::kInfeasible)
      r.message += ": converged to an infeasible point (max violation " + std::to_string(viol) + ")";
    if (r.status == NlpStatus::kAcceptable)
      r.message += ", accepted: feasible and KKT stationarity " + std::to_string(k.stationarity);
    return finish();
  }

 private:
  nlohmann::json o_;
  std::string alg_;
};

void register_nlopt(romopt::plugin::Registrar& r) {
  r.add<NlpSolver>(
      {.description = "NLopt local gradient-based solvers (SLSQP, AUGLAG+LBFGS, MMA, CCSAQ); "
                      "multipliers recovered from the KKT conditions",
       .options =
           {{"algorithm", OptionType::kString, "slsqp", "slsqp | auglag | mma | ccsaq",
             {"slsqp", "auglag", "mma", "ccsaq"}},
            {"xtol_rel", OptionType::kNumber, 1e-10, "relative x tolerance", {}},
            {"ftol_rel", OptionType::kNumber, 1e-14, "relative f tolerance", {}},
            {"maxeval", OptionType::kInt, 20000, "maximum objective evaluations", {}},
            {"time_limit", OptionType::kNumber, 0.0, "wall-clock limit in seconds (0: none)", {}},
            {"constraint_tol", OptionType::kNumber, 1e-10, "NLopt's constraint tolerance", {}},
            {"feasibility_tol", OptionType::kNumber, 1e-6,
             "a final point violating bounds/constraints by more is reported infeasible", {}},
            {"active_tol", OptionType::kNumber, 1e-6,
             "multiplier recovery: relative distance at which a side is active", {}},
            {"kkt_tol", OptionType::kNumber, 1e-6,
             "accept NLopt FAILURE/ROUNDOFF_LIMITED when feasible and stationarity <= kkt_tol", {}},
            {"local_xtol_rel", OptionType::kNumber, 1e-10, "auglag: LBFGS relative x tolerance", {}},
            {"local_ftol_rel", OptionType::kNumber, 1e-10, "auglag: LBFGS relative f tolerance", {}}},
       .open_options = false,
       .check_options = {},
       .create = [](const romopt::plugin::Options& o) { return std::make_unique<NloptSolver>(o); }});
}

}  // namespace
}  // namespace romopt::plugins::nlopt_solver

ROMOPT_PLUGIN("nlopt", "nlp_solver", "1.0.0", romopt::plugins::nlopt_solver::register_nlopt)
