#pragma once
// Recovery of Lagrange multipliers from the KKT stationarity conditions, for solvers that report
// none (NLopt) or to check reported ones.
//
// Given a (near-)optimal x, find λ_g, λ_x in the convention of nlp_problem.h,
//     ∇f(x) + J(x)ᵀ λ_g + λ_x = 0,
// with λ zero on inactive rows/bounds, λ ≥ 0 at an active upper side, ≤ 0 at an active lower
// side, free for equalities. Method: rows/bounds within `active_tol` of a side are active;
// bound multipliers are eliminated (λ_x,j = −(∇f + Jᵀλ_g)_j on active bounds); the remaining
// sparse linear least-squares problem min ‖(∇f + J_Aᵀ λ_A)_free‖ over the free variables is
// solved with SuiteSparseQR, with a tiny Tikhonov term (1e-9 relative) so that linearly
// dependent active rows get the minimum-norm multipliers; an active row or bound
// whose multiplier has the wrong sign is dropped from the active set and the problem re-solved
// (at most max_drops times).
#include <Eigen/Core>
#include <string>

#include "romopt/optim/nlp_problem.h"

namespace romopt::optim {

struct KktRecoveryOptions {
  /// A side is active when |value − bound| ≤ active_tol · max(1, |bound|).
  double active_tol = 1e-6;
  /// A multiplier has the wrong sign when it is below −sign_tol (upper) or above sign_tol (lower).
  double sign_tol = 1e-10;
  int max_drops = 100;
};

struct KktMultipliers {
  Eigen::VectorXd lambda_g;  ///< m
  Eigen::VectorXd lambda_x;  ///< n
  /// ‖∇f + Jᵀλ_g + λ_x‖∞ with the recovered multipliers.
  double stationarity = 0.0;
  int active_constraints = 0;  ///< rows in the final active set
  int active_bounds = 0;       ///< bounds in the final active set
  int drops = 0;               ///< sign corrections made
  bool ok = true;              ///< false if the least-squares solve failed (message says why)
  std::string message;
};

/// From given values: gradient (n), constraints (m), Jacobian (pattern + values), bounds.
KktMultipliers recover_kkt_multipliers(const Eigen::VectorXd& x, const Eigen::VectorXd& grad_f,
                                       const Eigen::VectorXd& g, const SparsityPattern& jac,
                                       const Eigen::VectorXd& jac_values, const NlpBounds& bounds,
                                       const KktRecoveryOptions& options = {});

/// Evaluates gradient, constraints and Jacobian of `p` at x first. ok = false (and the message
/// names the evaluation) if one of them fails.
KktMultipliers recover_kkt_multipliers(const NlpProblem& p, const Eigen::VectorXd& x,
                                       const KktRecoveryOptions& options = {});

/// ‖∇f + Jᵀλ_g + λ_x‖∞.
double kkt_stationarity(const Eigen::VectorXd& grad_f, const SparsityPattern& jac,
                        const Eigen::VectorXd& jac_values, const Eigen::VectorXd& lambda_g,
                        const Eigen::VectorXd& lambda_x);

}  // namespace romopt::optim
