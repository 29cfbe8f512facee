#pragma once
// A sparse finite-difference Hessian of the Lagrangian of any NlpProblem, for problems without
// an exact hessian() (e.g. the implicit-function-theorem sensitivity, modelopt/ift_sensitivity.h).
//
//   ∇ₓL(x) = σ ∇f(x) + J(x)ᵀ λ_g          (the bound term λ_xᵀx is linear: no curvature)
//   H ≈ columns of (∇ₓL(x + Δ) − ∇ₓL(x − Δ)) / 2, Δ = Σ_{j ∈ colour c} h_j e_j
//
// Pattern: H_ij can be nonzero only where the variables i and j share a constraint row (from
// jacobian_structure()) or where ∂(∇f)_i/∂x_j ≠ 0; the problem declares no objective Hessian
// pattern, so that part is found by n one-sided gradient probes (∇f only, cheap). Columns are
// grouped by a greedy distance-2 colouring of H's pattern (no two columns of a colour have a
// nonzero in a common row), so one colour costs 2 gradient + 2 Jacobian evaluations, and each
// entry is read off unmixed. The result is symmetrized (the mean of the (i, j) and (j, i)
// estimates) and returned as the LOWER triangle (row ≥ col), NlpProblem::hessian_structure()'s
// convention. Steps h_j = step · max(1, |x_j|); error O(h²) + O(ε_mach ‖∇L‖ / h).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "romopt/optim/nlp_problem.h"

namespace romopt::optim {

struct FdHessianOptions {
  double step = 1e-5;           ///< relative step h_j = step · max(1, |x_j|)
  bool probe_objective = true;  ///< find ∇²f's pattern by n gradient probes (false: assume none)
};

struct FdHessian {
  SparsityPattern pattern;  ///< lower triangle, row ≥ col, column-major order
  Eigen::VectorXd values;   ///< in pattern order
  int colors = 0;           ///< column groups (2 gradient + 2 Jacobian evaluations each)
  int gradient_probes = 0;  ///< one-sided ∇f probes spent on the objective's pattern
  bool ok = true;           ///< false if an evaluation failed (message names it)
  std::string message;
};

/// Lower-triangle pattern (row ≥ col, with the full diagonal) of the Hessian implied by a
/// Jacobian pattern (pairs of variables sharing a row), united with `extra` (any triangle).
SparsityPattern lagrangian_hessian_pattern(const SparsityPattern& jacobian, int n, const SparsityPattern& extra = {});

/// Greedy distance-2 colouring of the columns of the symmetric matrix whose lower triangle is
/// `lower` (n × n): colour[j] ∈ [0, colours). Columns of one colour share no nonzero row.
std::vector<int> color_symmetric_columns(const SparsityPattern& lower, int n, int& colors);

/// The entries (i, j) (lower triangle) where ∇f's i-th entry changes when x_j moves by
/// step · max(1, |x_j|) (n gradient evaluations). ok = false if one fails.
SparsityPattern objective_hessian_pattern(const NlpProblem& p, const Eigen::VectorXd& x, double step, bool& ok,
                                          std::string& message);

/// σ∇²f + Σ λ_i ∇²g_i at x by coloured central differences of ∇f and Jᵀλ (above).
FdHessian lagrangian_hessian_fd(const NlpProblem& p, const Eigen::VectorXd& x, double sigma,
                                const Eigen::VectorXd& lambda_g, const FdHessianOptions& options = {});

}  // namespace romopt::optim
