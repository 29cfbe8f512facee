#include "ipopt_nlp_solver.h"

#include "ipopt_kkt_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>
#include <mutex>
#include <optional>
#include <sstream>

#include "ipopt_options.h"
#include "ipopt_timing.h"
#include "romopt/common/error.h"
#include "romopt/optim/nlp_evaluator.h"

namespace romopt::plugins::ipopt {

using namespace romopt::optim;
using Ipopt::Index;
using Ipopt::Number;
using Clock = std::chrono::steady_clock;

namespace {

double ipopt_bound(double b) {
  if (b <= -kNlpBoundInf) return -1e20;
  if (b >= kNlpBoundInf) return 1e20;
  return b;
}

/// Ipopt's callbacks for one solve at a time. The object outlives a solve: Ipopt's ReOptimizeTNLP
/// (which keeps the algorithm's objects, the problem's spaces and MUMPS's symbolic factorization)
/// must be handed the TNLP of the previous solve, so each solve binds its problem to it anew.
class Tnlp : public Ipopt::TNLP {
 public:
  void bind(const NlpProblem& p, const NlpBounds& bounds, const NlpStart& start, NlpResult& result,
            Clock::time_point deadline, bool has_deadline) {
    ev_.emplace(p);
    bounds_.emplace(bounds);
    start_ = &start;
    r_ = &result;
    deadline_ = deadline;
    has_deadline_ = has_deadline;
    has_fixed_ = false;
    for (int j = 0; j < bounds_->x_lb.size(); ++j) has_fixed_ |= bounds_->x_lb[j] == bounds_->x_ub[j];
    user_stopped = timed_out = finalized = false;
    iterations = 0;
    last_jac_x.clear();
    last_jac.clear();
  }

  bool user_stopped = false;
  bool timed_out = false;
  NlpEvaluator& evaluator() { return *ev_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = ev_->n();
    m = ev_->m();
    nnz_jac_g = ev_->jac_nnz();
    nnz_h_lag = ev_->hess_nnz();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) x_l[i] = ipopt_bound(bounds_->x_lb[i]), x_u[i] = ipopt_bound(bounds_->x_ub[i]);
    for (Index i = 0; i < m; ++i) g_l[i] = ipopt_bound(bounds_->g_lb[i]), g_u[i] = ipopt_bound(bounds_->g_ub[i]);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x)
      for (Index i = 0; i < n; ++i) x[i] = start_->x0[i];
    if (init_z) {
      for (Index i = 0; i < n; ++i) {
        const double l = start_->lambda_x.size() == n ? start_->lambda_x[i] : 0.0;
        z_L[i] = std::max(0.0, -l);
        z_U[i] = std::max(0.0, l);
      }
    }
    if (init_lambda)
      for (Index i = 0; i < m; ++i) lambda[i] = start_->lambda_g.size() == m ? start_->lambda_g[i] : 0.0;
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override { return ev_->objective(x, f); }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override { return ev_->gradient(x, g); }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    return ev_->constraints(x, g);
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol,
                  Number* values) override {
    if (!values) {
      const SparsityPattern s = ev_->problem().jacobian_structure();
      for (int k = 0; k < s.nnz(); ++k) iRow[k] = s.rows[k], jCol[k] = s.cols[k];
      return true;
    }
    if (!ev_->jacobian(x, values)) return false;
    if (has_fixed_) {  // only fix_fixed_variable_multipliers needs it
      last_jac_x.assign(x, x + n);
      last_jac.assign(values, values + nele);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* iRow, Index* jCol, Number* values) override {
    if (!ev_->problem().has_hessian()) return false;
    if (!values) {
      const SparsityPattern s = ev_->problem().hessian_structure();
      for (int k = 0; k < s.nnz(); ++k) iRow[k] = s.rows[k], jCol[k] = s.cols[k];
      return true;
    }
    return ev_->hessian(x, obj_factor, lambda, values);
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number inf_pr,
                             Number inf_du, Number, Number, Number regularization_size, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    if (has_deadline_ && Clock::now() > deadline_) {
      timed_out = true;
      return false;
    }
    bool go = true;
    try {
      go = ev_->problem().on_iteration({iter, obj_value, inf_pr, inf_du, regularization_size});
    } catch (...) {
      go = false;
    }
    if (!go) user_stopped = true;
    return go;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number* g, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    finalized = true;
    r_->x = Eigen::Map<const Eigen::VectorXd>(x, n);
    r_->lambda_x.resize(n);
    for (Index i = 0; i < n; ++i) r_->lambda_x[i] = z_U[i] - z_L[i];
    r_->g = m > 0 ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(g, m)) : Eigen::VectorXd(0);
    r_->lambda_g = m > 0 ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(lambda, m))
                        : Eigen::VectorXd(0);
    r_->f = obj_value;
  }

  int iterations = 0;
  bool finalized = false;
  /// The last Jacobian Ipopt asked for and its point: the solution's, at a converged solve.
  std::vector<double> last_jac_x, last_jac;

 private:
  std::optional<NlpEvaluator> ev_;
  std::optional<NlpBounds> bounds_;
  const NlpStart* start_ = nullptr;
  NlpResult* r_ = nullptr;
  Clock::time_point deadline_;
  bool has_deadline_ = false;
  bool has_fixed_ = false;  ///< a variable with x_lb == x_ub
};

NlpStatus map_status(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Feasible_Point_Found: return NlpStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level: return NlpStatus::kAcceptable;
    case Ipopt::Infeasible_Problem_Detected: return NlpStatus::kInfeasible;
    case Ipopt::User_Requested_Stop: return NlpStatus::kUserStop;
    case Ipopt::Maximum_Iterations_Exceeded: return NlpStatus::kIterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded: return NlpStatus::kTimeLimit;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition: return NlpStatus::kInvalidProblem;
    case Ipopt::Invalid_Number_Detected: return NlpStatus::kEvaluationError;
    default: return NlpStatus::kFailed;
  }
}

const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}

/// Ipopt 3.11 reports zero bound multipliers for fixed variables (x_lb == x_ub, removed as
/// parameters): recover them from stationarity, λ_x,j = −(∇f + Jᵀλ_g)_j. `jac`: the Jacobian
/// Ipopt last evaluated and its point, used when that point is the solution's.
void fix_fixed_variable_multipliers(const NlpProblem& p, const NlpBounds& b, NlpResult& r,
                                    const std::vector<double>& jac_x, const std::vector<double>& jac) {
  bool any = false;
  for (int j = 0; j < b.x_lb.size(); ++j) any |= (b.x_lb[j] == b.x_ub[j]);
  if (!any) return;
  NlpEvaluator ev(p);
  Eigen::VectorXd grad(ev.n()), jv(ev.jac_nnz());
  if (!ev.gradient(r.x.data(), grad.data())) return;
  const bool same_point = static_cast<int>(jac_x.size()) == r.x.size() &&
                          static_cast<int>(jac.size()) == jv.size() &&
                          std::equal(jac_x.begin(), jac_x.end(), r.x.data());
  if (same_point) jv = Eigen::Map<const Eigen::VectorXd>(jac.data(), jv.size());
  else if (!ev.jacobian(r.x.data(), jv.data())) return;
  const SparsityPattern s = p.jacobian_structure();
  for (int k = 0; k < s.nnz(); ++k) grad[s.cols[k]] += jv[k] * r.lambda_g[s.rows[k]];
  for (int j = 0; j < b.x_lb.size(); ++j)
    if (b.x_lb[j] == b.x_ub[j]) r.lambda_x[j] = -grad[j];
}

/// What Ipopt fixes when it first builds a problem's algorithm: its dimensions and sparsity, which
/// variables are fixed and which bounds are finite (its spaces), which rows are equalities, and
/// the options the algorithm is built from. With `reuse_structure`, a solve whose shape equals the
/// previous one's reuses that algorithm (ReOptimizeTNLP with warm_start_same_structure), MUMPS's
/// instance and its symbolic factorization; any difference builds it anew. Off by default: some
/// state survives in Ipopt's objects (a repeated Rosenbrock solve ends 1e-12 away from a fresh
/// build's), and a study's figures must not depend on which solves a worker process did before.
struct Shape {
  int n = 0, m = 0;
  std::vector<int> jac_rows, jac_cols, hess_rows, hess_cols;
  std::vector<char> x_kind, g_kind;  ///< bit 0: finite lower bound, bit 1: finite upper, 4: fixed / equality
  bool has_hessian = false, warm = false;
  std::string options;
  bool operator==(const Shape&) const = default;
};

char bound_kind(double lb, double ub, double lower_inf, double upper_inf) {
  if (lb == ub) return 4;
  return static_cast<char>((ipopt_bound(lb) > lower_inf ? 1 : 0) | (ipopt_bound(ub) < upper_inf ? 2 : 0));
}

Shape shape_of(const NlpProblem& p, const NlpBounds& b, bool warm, const nlohmann::json& options) {
  Shape s;
  s.n = p.num_variables();
  s.m = p.num_constraints();
  const SparsityPattern j = p.jacobian_structure();
  s.jac_rows = j.rows;
  s.jac_cols = j.cols;
  s.has_hessian = p.has_hessian();
  if (s.has_hessian) {
    const SparsityPattern h = p.hessian_structure();
    s.hess_rows = h.rows;
    s.hess_cols = h.cols;
  }
  // Ipopt's own thresholds for an infinite bound (its options nlp_lower/upper_bound_inf)
  const double lower_inf = options.value("nlp_lower_bound_inf", -1e19);
  const double upper_inf = options.value("nlp_upper_bound_inf", 1e19);
  s.x_kind.resize(s.n);
  for (int i = 0; i < s.n; ++i) s.x_kind[i] = bound_kind(b.x_lb[i], b.x_ub[i], lower_inf, upper_inf);
  s.g_kind.resize(s.m);
  for (int i = 0; i < s.m; ++i) s.g_kind[i] = bound_kind(b.g_lb[i], b.g_ub[i], lower_inf, upper_inf);
  s.warm = warm;
  s.options = options.dump();
  return s;
}

/// Statuses after which Ipopt's objects may be half built: the next solve builds them anew.
bool leaves_objects_usable(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Invalid_Option:
    case Ipopt::Invalid_Problem_Definition:
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Unrecoverable_Exception:
    case Ipopt::NonIpopt_Exception_Thrown:
    case Ipopt::Insufficient_Memory:
    case Ipopt::Internal_Error: return false;
    default: return true;
  }
}

}  // namespace

struct IpoptNlpSolver::Session {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<Tnlp> tnlp;  ///< the last solve's, for ReOptimizeTNLP
  std::optional<Shape> shape;  ///< the last solve's shape; empty: nothing to reuse
};

IpoptNlpSolver::IpoptNlpSolver(nlohmann::json options) : options_(std::move(options)) {
  std::vector<Issue> issues;
  check_options(options_, issues);
  if (!issues.empty()) throw InputError(issues);
  if (options_.contains("time_limit")) time_limit_ = options_["time_limit"].get<double>();
}

std::vector<ProblemClass> IpoptNlpSolver::supported_classes() const {
  return {ProblemClass::kUnconstrained, ProblemClass::kBounds,     ProblemClass::kEqualities,
          ProblemClass::kInequalities,  ProblemClass::kDegenerate, ProblemClass::kInfeasible,
          ProblemClass::kEvaluationErrors, ProblemClass::kWarmStart, ProblemClass::kLarge,
          ProblemClass::kExactHessian};
}

NlpResult IpoptNlpSolver::solve(const NlpProblem& problem, const NlpStart& start) {
  const auto t0 = Clock::now();
  NlpResult r;
  r.details["solver"] = "ipopt";
  r.details["multipliers"] = "solver";
  const int n = problem.num_variables(), m = problem.num_constraints();
  if (start.x0.size() != n)
    throw InputError("ipopt: start.x0 has " + std::to_string(start.x0.size()) +
                     " entries, the problem '" + problem.name() + "' has n = " + std::to_string(n));
  if (start.lambda_g.size() != 0 && start.lambda_g.size() != m)
    throw InputError("ipopt: start.lambda_g has " + std::to_string(start.lambda_g.size()) +
                     " entries, expected m = " + std::to_string(m) + " or none");
  if (start.lambda_x.size() != 0 && start.lambda_x.size() != n)
    throw InputError("ipopt: start.lambda_x has " + std::to_string(start.lambda_x.size()) +
                     " entries, expected n = " + std::to_string(n) + " or none");
  auto finish = [&](NlpResult& res) {
    res.wall_time = std::chrono::duration<double>(Clock::now() - t0).count();
    return res;
  };
  const auto issues = check_problem(problem);
  if (!issues.empty()) {
    r.status = NlpStatus::kInvalidProblem;
    r.message = "invalid problem '" + problem.name() + "': " + issues.front();
    r.x = start.x0;
    return finish(r);
  }

  std::lock_guard<std::mutex> lock(solve_mutex());
  const IpoptTimesScope times(needs_ipopt_times(options_));
  if (!session_) {
    session_ = std::make_shared<Session>();
    session_->app = IpoptApplicationFactory();
  }
  // Every option a solve sets is set at every solve (the application keeps them between solves).
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = session_->app;
  auto ol = app->Options();
  ol->SetStringValue("sb", "yes");  // no banner
  ol->SetIntegerValue("print_level", 0);
  ol->SetStringValue("hessian_approximation", problem.has_hessian() ? "exact" : "limited-memory");
  // MUMPS's extra workspace: Ipopt's default, 1000 %, has MUMPS allocate and clear 11x its estimate
  // at every factorization (a fifth of a Cassie walking solve went into memset and page faults);
  // 100 % is MUMPS's own default scale, and Ipopt still raises it when a factorization runs out.
  ol->SetIntegerValue("mumps_mem_percent", 100);
  // Start close to a given primal-dual point (Ipopt's recommended warm-start settings), else
  // Ipopt's defaults.
  const bool warm = start.has_duals();
  ol->SetStringValue("warm_start_init_point", warm ? "yes" : "no");
  ol->SetNumericValue("warm_start_bound_push", warm ? 1e-9 : 1e-3);
  ol->SetNumericValue("warm_start_slack_bound_push", warm ? 1e-9 : 1e-3);
  ol->SetNumericValue("warm_start_mult_bound_push", warm ? 1e-9 : 1e-3);
  ol->SetNumericValue("mu_init", warm ? 1e-6 : 0.1);
  std::string err;
  const bool block_ldl = options_.value("kkt_solver", std::string("mumps")) == "block_ldl";
  r.details["kkt_solver"] = block_ldl ? "block_ldl" : "mumps";
  if (block_ldl && !use_block_ldl(*app, problem, err)) {
    r.status = NlpStatus::kFailed;
    r.message = err;
    r.x = start.x0;
    return finish(r);
  }
  if (!apply_options(*app, options_, err)) {
    r.status = NlpStatus::kFailed;
    r.message = err;
    r.x = start.x0;
    return finish(r);
  }
  const long fallbacks_before = block_ldl ? block_ldl_fallbacks() : 0;
  const long reanalyses_before = block_ldl ? block_ldl_reanalyses() : 0;
  const NlpBounds bounds(problem);  // one evaluation of the bounds for the whole solve
  std::optional<Shape> shape;
  if (options_.value("reuse_structure", false))
    shape = shape_of(problem, bounds, warm, options_);
  const bool reuse = shape && session_->shape && *shape == *session_->shape;
  ol->SetStringValue("warm_start_same_structure", reuse ? "yes" : "no");
  session_->shape.reset();  // set again below once this solve has left Ipopt's objects usable
  Ipopt::ApplicationReturnStatus st = Ipopt::Solve_Succeeded;
  if (!reuse) {
    std::istringstream no_file;
    st = app->Initialize(no_file);
    if (st != Ipopt::Solve_Succeeded) {
      r.status = NlpStatus::kFailed;
      r.message = std::string("Ipopt initialization failed: ") + status_name(st);
      r.x = start.x0;
      return finish(r);
    }
    session_->tnlp = new Tnlp;
  }
  const double time_limit = optim::effective_time_limit(time_limit_, start);
  const bool has_deadline = time_limit > 0;
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(time_limit));
  Ipopt::SmartPtr<Tnlp> tnlp = session_->tnlp;
  tnlp->bind(problem, bounds, start, r, deadline, has_deadline);
  try {
    st = reuse ? app->ReOptimizeTNLP(GetRawPtr(tnlp)) : app->OptimizeTNLP(GetRawPtr(tnlp));
  } catch (const std::exception& e) {
    st = Ipopt::NonIpopt_Exception_Thrown;
    r.message = e.what();
  }
  r.details["reused_structure"] = reuse;
  if (shape && leaves_objects_usable(st)) session_->shape = std::move(shape);
  r.details["native_status"] = status_name(st);
  if (block_ldl) {
    r.details["kkt_fallbacks"] = block_ldl_fallbacks() - fallbacks_before;
    r.details["kkt_reanalyses"] = block_ldl_reanalyses() - reanalyses_before;
  }
  r.status = map_status(st);
  if (r.message.empty()) r.message = status_name(st);
  if (st == Ipopt::User_Requested_Stop && tnlp->timed_out) {
    r.status = NlpStatus::kTimeLimit;
    r.message = "wall-clock time limit of " + std::to_string(time_limit) + " s reached";
  }
  NlpEvaluator& ev = tnlp->evaluator();
  r.details["evaluation_failures"] = ev.failures();
  if (ev.failures() > 0 && !r.ok() && r.status != NlpStatus::kUserStop &&
      r.status != NlpStatus::kTimeLimit && r.status != NlpStatus::kIterationLimit) {
    r.status = NlpStatus::kEvaluationError;
    r.failed_evaluation = ev.last_failure();
    r.message = "evaluation error: " + ev.last_failure_message() + " (Ipopt: " +
                status_name(st) + ")";
  }
  Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
  r.iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : tnlp->iterations;
  if (!tnlp->finalized) {
    r.x = start.x0;
    r.g = Eigen::VectorXd::Zero(m);
    r.lambda_g = Eigen::VectorXd::Zero(m);
    r.lambda_x = Eigen::VectorXd::Zero(n);
    double f = 0;
    if (NlpEvaluator(problem).objective(r.x.data(), f)) r.f = f;
  } else {
    // Ipopt's g is of its relaxed internal form; report g(x) and f(x) of the returned x.
    NlpEvaluator post(problem);
    Eigen::VectorXd g(m);
    double f = 0;
    if (post.constraints(r.x.data(), g.data())) r.g = g;
    if (post.objective(r.x.data(), f)) r.f = f;
    if (r.ok()) fix_fixed_variable_multipliers(problem, bounds, r, tnlp->last_jac_x, tnlp->last_jac);
  }
  return finish(r);
}

}  // namespace romopt::plugins::ipopt
