#pragma once
// Solving a WalkingProblem and checking its solution: constraint violation (worst block named),
// re-integration drift of the solved inputs and forces with the project's own dynamics, the
// cost and its parts, and the trajectory at the knots as JSON (docs/trajopt.md).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/optim/nlp_solver.h"
#include "romopt/trajopt/walking_problem.h"

namespace romopt::trajopt {

struct ViolationReport {
  double max = 0;     ///< max over rows and bounds of the distance to the feasible interval
  std::string where;  ///< the block (or "bounds") where it is largest
};
ViolationReport constraint_violation(const WalkingProblem& p, const Eigen::VectorXd& x);

/// Re-integrates each interval from the solved knot state with the solved inputs (linear in
/// time) and forces (quadratic through knot, collocation point and knot): RK4 with `substeps`
/// steps of the unconstrained dynamics M v̇ + h = B u + Jᵀλ. Largest end-of-interval error in
/// q (tangent norm) and v.
struct DriftReport {
  double q = 0, v = 0;
};
DriftReport integration_drift(const WalkingProblem& p, const Eigen::VectorXd& x, int substeps = 20);

struct WalkingSolution {
  optim::NlpResult result;
  bool solved = false;     ///< the solver converged
  double cost = 0;
  std::vector<std::pair<std::string, double>> cost_parts;
  ViolationReport violation;
  DriftReport drift;
  double solve_seconds = 0;  ///< both solves' when retried
  /// The exact-Hessian solve crawled and was retried, from the same start, without second
  /// derivatives (optim::WithoutHessian); `result` is the retry's if it solved.
  bool first_order_retry = false;
  int exact_hessian_iterations = 0;  ///< of the first solve, when retried
  /// Why: "regularized" (the Hessian needed inertia correction at 50 iterations in a row; if the
  /// retry fails, the exact solve is run again to its end) or "iteration_limit".
  std::string retry_reason;
  /// Everything, with the trajectory (t, q, v, v̇, u, λ, y, ẏ, τ at the knots, v⁺, Λ).
  nlohmann::json to_json(const WalkingProblem& p) const;
};

/// Solves and checks. Never throws for solver failures (they are the status). A solve that crawls
/// with the exact Hessian (50 regularized iterations in a row, or the iteration limit) is retried
/// once without it.
WalkingSolution solve_walking(const WalkingProblem& p, optim::NlpSolver& solver, const optim::NlpStart& start);

}  // namespace romopt::trajopt
