#pragma once
// The `nlp_solver` plugin kind: solves an NlpProblem (romopt/optim/nlp_problem.h) and returns
// primal AND dual values, in the sign convention documented there:
//   ∇f(x*) + J(x*)ᵀ λ_g + λ_x = 0,  λ > 0 at an active upper bound, < 0 at an active lower bound.
//
//   auto s = romopt::plugin::Registry::global().create<romopt::optim::NlpSolver>(
//       "ipopt", {{"tol", 1e-8}, {"max_iter", 500}});
//   NlpResult r = s->solve(problem, NlpStart{x0});
//   if (r.ok()) use(r.x, r.lambda_g);
//   NlpStart warm = NlpStart::from(r);   // primal + dual warm start of a nearby problem
//
// Options are given when the solver is created (plugin options); a solver object may be reused
// for many solves but is not thread-safe (Ipopt's MUMPS is not even re-entrant: the ipopt plugin
// serializes solves process-wide).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/optim/nlp_problem.h"

namespace romopt::optim {

enum class NlpStatus {
  kSolved,           ///< converged to the solver's tolerance
  kAcceptable,       ///< converged to a looser, "acceptable" tolerance
  kInfeasible,       ///< (locally) infeasible: no feasible point found / converged to infeasibility
  kIterationLimit,   ///< iteration or evaluation limit reached
  kTimeLimit,        ///< time limit reached
  kEvaluationError,  ///< an evaluation failed (returned false, threw, or gave NaN/inf) and the
                     ///< solver could not recover; NlpResult::failed_evaluation says which
  kInvalidProblem,   ///< malformed problem (see check_problem) or unsupported by this solver
  kUserStop,         ///< NlpProblem::on_iteration returned false
  kFailed,           ///< any other solver failure (message says what)
};
const char* to_string(NlpStatus s);

/// Which evaluation failed.
enum class NlpEvaluation { kNone, kObjective, kGradient, kConstraints, kJacobian, kHessian };
const char* to_string(NlpEvaluation e);

/// Problem classes a solver may claim (the conformance suite runs only what a solver claims).
enum class ProblemClass {
  kUnconstrained,       ///< no constraints, no bounds
  kBounds,              ///< variable bounds
  kEqualities,          ///< g_lb == g_ub rows
  kInequalities,        ///< one- or two-sided inequality rows
  kDegenerate,          ///< weakly active constraints/bounds (zero multipliers at active sets)
  kInfeasible,          ///< reports kInfeasible on an infeasible problem
  kEvaluationErrors,    ///< reports kEvaluationError (naming the evaluation) on NaN / throw
  kWarmStart,           ///< uses NlpStart's multipliers: fewer iterations from a good start
  kLarge,               ///< thousands of sparse variables in reasonable time
  kExactHessian,        ///< uses NlpProblem::hessian when provided (so its failures show)
};
const char* to_string(ProblemClass c);

struct NlpResult;

/// Initial point and optional dual warm start. Empty lambda vectors: not given.
struct NlpStart {
  Eigen::VectorXd x0;        ///< size n (required)
  Eigen::VectorXd lambda_g;  ///< size m or empty
  Eigen::VectorXd lambda_x;  ///< size n or empty (signed, z_U − z_L)
  /// This solve's wall-clock limit, s (0: none beyond the solver's own `time_limit` option; both
  /// set: the smaller). A caller with a real-time budget that spans several solves (a retry
  /// after a failed one) gives each the time left; the status is then kTimeLimit.
  double time_limit = 0.0;
  NlpStart() = default;
  explicit NlpStart(Eigen::VectorXd x) : x0(std::move(x)) {}
  bool has_duals() const { return lambda_g.size() > 0 || lambda_x.size() > 0; }
  /// Primal and dual warm start from a previous result.
  static NlpStart from(const NlpResult& r);
};

/// The wall-clock limit a solve runs under: the smaller of a solver's option and the start's that
/// are positive (0: none).
inline double effective_time_limit(double option, const NlpStart& start) {
  if (option > 0 && start.time_limit > 0) return option < start.time_limit ? option : start.time_limit;
  return option > 0 ? option : (start.time_limit > 0 ? start.time_limit : 0.0);
}

struct NlpResult {
  NlpStatus status = NlpStatus::kFailed;
  std::string message;        ///< solver's status text; for errors, what failed
  NlpEvaluation failed_evaluation = NlpEvaluation::kNone;  ///< set for kEvaluationError
  Eigen::VectorXd x;          ///< n, the final iterate
  double f = 0.0;             ///< f(x)
  Eigen::VectorXd g;          ///< m, g(x)
  Eigen::VectorXd lambda_g;   ///< m, constraint multipliers (convention above)
  Eigen::VectorXd lambda_x;   ///< n, bound multipliers z_U − z_L
  int iterations = 0;         ///< solver-defined
  double wall_time = 0.0;     ///< seconds spent in solve()
  /// Solver-specific: at least {"solver": name}; e.g. {"multipliers": "recovered",
  /// "kkt_residual": ..., "native_status": ...}.
  nlohmann::json details = nlohmann::json::object();
  bool ok() const { return status == NlpStatus::kSolved || status == NlpStatus::kAcceptable; }
};

/// JSON of a result (status as its string, vectors as arrays, details as is).
nlohmann::json to_json(const NlpResult& r);

class NlpSolver {
 public:
  /// Plugins built against another version of this class are refused: bump "nlp_solver"'s version in
  /// romopt::plugin::kInterfaces (romopt/plugin/abi.h) on any incompatible change to it.
  static constexpr const char* kKind = "nlp_solver";
  virtual ~NlpSolver() = default;

  /// Solves `problem` from `start`. Never throws for solver or evaluation failures (those are a
  /// status); throws InputError only for a start of the wrong size.
  virtual NlpResult solve(const NlpProblem& problem, const NlpStart& start) = 0;

  /// The classes this solver (with its current options) claims to handle.
  virtual std::vector<ProblemClass> supported_classes() const = 0;
  bool supports(ProblemClass c) const;
  /// Whether every class of `classes` is supported.
  bool supports_all(const std::vector<ProblemClass>& classes) const;

  /// Short name for messages, e.g. "ipopt" or "nlopt(slsqp)".
  virtual std::string name() const = 0;
};

/// Max violation of bounds and constraints of (x, g) — helper for solvers and tests.
double max_violation(const NlpBounds& b, const Eigen::VectorXd& x, const Eigen::VectorXd& g);

}  // namespace romopt::optim
