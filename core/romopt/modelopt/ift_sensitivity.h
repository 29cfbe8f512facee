#pragma once
// Implicit-function-theorem (IFT) sensitivity of a solved NLP with respect to a parameter t
// (the authors' earlier method; docs/modelopt.md "Gradient checks").
//
// At a KKT point (x*, λ*) of  min f(x; t)  s.t.  g_lb ≤ g(x; t) ≤ g_ub, x_lb ≤ x ≤ x_ub, with the
// active set A (equalities, inequality rows within active_tol of a side, and variables at a
// bound, classified as in optim/kkt_multipliers.h) held fixed, differentiating
//   ∇ₓL = ∇f + Jᵀλ_g + λ_x = 0,   g_A(x; t) = const,   x_B = const
// in t gives, over the free variables F (active bounds: dx_B = 0),
//   [ H_FF  J_AFᵀ ] [ dx_F ]     [ ∂(∇ₓL)_F/∂t ]
//   [ J_AF   0    ] [ dλ_A ] = − [ ∂g_A/∂t     ]
// with H = ∇²ₓL (σ = 1, the solver's λ_g). The KKT matrix is factorized once by SuiteSparseQR
// (rank-revealing: a degenerate active set shows as rank < size) and solved for any number of
// right-hand sides. The directional derivative of the optimal cost is dJ = ∇f·dx + ∂f/∂t.
//
// Note: with λ zero off A, ∇f·dx = −λ_Aᵀ J_A dx − λ_x·dx = λ_Aᵀ ∂g_A/∂t whenever the second
// block row is solved exactly — the Envelope-Theorem value. The two differ only by the KKT
// residual of (x*, λ*), the multipliers of rows classified inactive, and the accuracy of the
// solve; the IFT's own content is dx (compare it with re-solved finite differences of x*).
#include <Eigen/Core>
#include <memory>
#include <string>

#include "romopt/optim/nlp_problem.h"

namespace romopt::modelopt {

struct IftOptions {
  /// A side is active when |value − bound| ≤ active_tol · max(1, |bound|).
  double active_tol = 1e-6;
  /// An active inequality whose |multiplier| is below this is counted as weakly active
  /// (degenerate: the derivative may be one-sided there). It is kept in the active set.
  double weak_multiplier_tol = 1e-8;
  /// Use the problem's hessian() if has_hessian(); otherwise (or with force_fd_hessian) the
  /// coloured finite-difference Hessian (optim/lagrangian_hessian_fd.h) with this relative step.
  double hessian_step = 1e-5;
  bool force_fd_hessian = false;
};

struct IftInfo {
  std::string hessian = "none";  ///< "exact" or "finite differences"
  int hessian_colors = 0;        ///< colours of the FD Hessian (0 when exact)
  int hessian_nnz = 0;           ///< lower-triangle entries
  int free_variables = 0, active_rows = 0, active_inequalities = 0, active_bounds = 0;
  int weakly_active = 0;  ///< active inequality rows and bounds with |λ| < weak_multiplier_tol
  int kkt_size = 0, kkt_nnz = 0;
  int kkt_rank = 0;  ///< SuiteSparseQR's numerical rank (kkt_size: nonsingular)
  double hessian_seconds = 0, factor_seconds = 0;
};

class IftSensitivity {
 public:
  /// Builds the active set, the Hessian and the KKT matrix at (x, λ_g, λ_x) of `p` and factorizes
  /// it. Check ok() (false: an evaluation or the factorization failed; message() says which).
  IftSensitivity(const optim::NlpProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda_g,
                 const Eigen::VectorXd& lambda_x, const IftOptions& options = {});
  ~IftSensitivity();
  IftSensitivity(const IftSensitivity&) = delete;
  IftSensitivity& operator=(const IftSensitivity&) = delete;

  bool ok() const { return ok_; }
  const std::string& message() const { return message_; }
  const IftInfo& info() const { return info_; }
  /// Whether row i / variable j is in the active set.
  bool row_active(int i) const { return row_index_[i] >= 0; }
  bool bound_active(int j) const { return col_index_[j] < 0; }

  /// dx (n, zero on active bounds) for t-derivatives dgradL_dt = ∂(∇ₓL)/∂t (n) and
  /// dg_dt = ∂g/∂t (m; only the active rows are read). `residual` (optional): the KKT solve's
  /// ‖K z − b‖∞ / max(1, ‖b‖∞). Empty on failure (ok() false).
  Eigen::VectorXd solve(const Eigen::VectorXd& dgradL_dt, const Eigen::VectorXd& dg_dt,
                        double* residual = nullptr) const;

 private:
  struct Factor;
  bool ok_ = true;
  std::string message_;
  IftInfo info_;
  int n_ = 0, m_ = 0;
  std::vector<int> row_index_, col_index_;  // KKT position of active rows (−1: inactive) / free vars (−1: at a bound)
  std::unique_ptr<Factor> factor_;
};

}  // namespace romopt::modelopt
