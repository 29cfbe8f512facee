#pragma once
// The `qp_solver` plugin kind: solves a dense QpProblem (romopt/optim/qp_problem.h), with an
// optional warm start from a previous active set.
//
//   auto qp = romopt::plugin::Registry::global().create<romopt::optim::QpSolver>(
//       "active_set_qp", {{"max_iterations", 200}});
//   QpResult r = qp->solve(problem);                 // cold
//   QpWarmStart w = QpWarmStart::from(r);
//   r = qp->solve(problem_next_tick, &w);            // warm
//   // Allocation-free path for repeated solves of one size (2 kHz controllers):
//   qp->solve_into(problem_next_tick, &w, r);        // reuses r's storage
//
// A QpSolver object keeps workspace between solves: it is not thread-safe; use one per thread.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "romopt/optim/qp_problem.h"

namespace romopt::optim {

enum class QpStatus {
  kSolved,          ///< KKT point found to the solver's tolerance
  kInfeasible,      ///< the constraints admit no point. Crossed sides (l > u somewhere) are
                    ///< kInfeasible in active_set_qp; other solvers may say kInvalidProblem
  kIterationLimit,  ///< max_iterations reached; x is the last iterate (not necessarily feasible)
  kInvalidProblem,  ///< sizes disagree, NaN input, or H not positive definite for a solver that
                    ///< needs it; `message` says which
};
const char* to_string(QpStatus s);

/// State of one two-sided row or bound in an active set.
enum class QpBound : std::int8_t {
  kInactive = 0,
  kLower = -1,    ///< at its lower side (multiplier ≤ 0)
  kUpper = 1,     ///< at its upper side (multiplier ≥ 0)
  kEquality = 2,  ///< lower == upper: always active, multiplier of either sign
};

/// Which inequality rows and bounds are active. The rows of A_eq are always active and are not
/// listed. An empty vector means "all inactive" (e.g. no bounds).
struct QpActiveSet {
  std::vector<QpBound> in;  ///< size m_in (or 0)
  std::vector<QpBound> x;   ///< size n (or 0)
  int size() const;         ///< number of entries != kInactive
  void clear() { in.clear(); x.clear(); }
};

struct QpResult {
  QpStatus status = QpStatus::kInvalidProblem;
  Eigen::VectorXd x;          ///< n
  double objective = 0.0;     ///< ½ xᵀHx + gᵀx at x
  Eigen::VectorXd lambda_eq;  ///< m_eq, sign convention in qp_problem.h
  Eigen::VectorXd lambda_in;  ///< m_in: > 0 at upper, < 0 at lower
  Eigen::VectorXd lambda_x;   ///< n:    > 0 at upper, < 0 at lower (0 when there are no bounds)
  QpActiveSet active_set;     ///< the final active set (what QpWarmStart::from carries over)
  int iterations = 0;         ///< solver-defined; for active-set solvers: active-set changes
  double solve_time_s = 0.0;  ///< wall time of solve()
  std::string message;        ///< empty when solved; else why not
  bool ok() const { return status == QpStatus::kSolved; }
};

/// A warm start. Active-set solvers use `active_set` (entries of the wrong size are ignored, so
/// a warm start from a differently sized problem degrades to a cold start); others may use `x`
/// (size n, or empty) and the multipliers.
struct QpWarmStart {
  QpActiveSet active_set;
  Eigen::VectorXd x;          ///< optional
  Eigen::VectorXd lambda_eq;  ///< optional
  Eigen::VectorXd lambda_in;  ///< optional
  Eigen::VectorXd lambda_x;   ///< optional
  static QpWarmStart from(const QpResult& r);
  /// Same as from(), into existing storage (no allocation when sizes are unchanged).
  void assign(const QpResult& r);
};

/// What a solver can do; lets the conformance suite pick its checks.
struct QpSolverTraits {
  bool warm_start_reduces_iterations = false;  ///< warm from a near-optimal active set is cheaper
  bool requires_positive_definite = true;      ///< H must be positive definite (else kInvalidProblem)
  bool allocation_free = false;                ///< solve_into allocates nothing on same-size repeats
};

class QpSolver {
 public:
  /// Plugins built against another version of this class are refused: bump "qp_solver"'s version in
  /// romopt::plugin::kInterfaces (romopt/plugin/abi.h) on any incompatible change to it.
  static constexpr const char* kKind = "qp_solver";
  virtual ~QpSolver() = default;

  /// Solves `problem`. Never throws for bad problem data: that is kInvalidProblem.
  virtual QpResult solve(const QpProblem& problem, const QpWarmStart* warm = nullptr) {
    QpResult r;
    solve_into(problem, warm, r);
    return r;
  }
  /// Same as solve(), writing into `result` (reusing its storage). Implement at least this one.
  virtual void solve_into(const QpProblem& problem, const QpWarmStart* warm, QpResult& result) = 0;

  virtual QpSolverTraits traits() const { return {}; }
};

}  // namespace romopt::optim
