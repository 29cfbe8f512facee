#pragma once
// Sparse nonlinear programs, solver-agnostic (the layout of CasADi's nlpsol and Ipopt's TNLP).
//
//   minimize    f(x)                      x ∈ Rⁿ
//   subject to  g_lb ≤ g(x) ≤ g_ub        g: Rⁿ → Rᵐ   (g_lb[i] == g_ub[i]: an equality)
//               x_lb ≤ x ≤ x_ub
//
// Infinite bounds: use ±kNlpInfinity (= ±∞); any |bound| ≥ kNlpBoundInf (1e19) is also taken as
// infinite (so Ipopt's customary ±1e20 works too).
//
// Multiplier sign convention (Ipopt's; the whole project's gradient is λ*ᵀ ∂g/∂θ):
//   Lagrangian    L(x, λ_g, λ_x) = f(x) + λ_gᵀ g(x) + λ_xᵀ x
//   stationarity  ∇f(x*) + J(x*)ᵀ λ_g + λ_x = 0
//   λ_g[i] > 0 only where g_i is at its upper bound, < 0 only at its lower bound, free for an
//   equality, 0 where inactive; λ_x[j] likewise for x_j (λ_x = z_U − z_L in Ipopt's terms).
//
// Derivatives are structural: the Jacobian pattern (row, col pairs, 0-based, no duplicates) is
// declared ONCE by jacobian_structure() and never depends on x; values are written in that order.
// The Hessian of the Lagrangian σ∇²f + Σ λ_i ∇²g_i is optional (has_hessian()); its pattern is
// the LOWER triangle (row ≥ col).
//
// Evaluations return false or throw on failure (e.g. a model that cannot be evaluated there);
// solvers also treat a non-finite output as a failure. A failure is reported in NlpResult as an
// evaluation_error naming the evaluation, never as a crash.
//
// Evaluation methods are const: a problem may cache in `mutable` members but must not change its
// dimensions, bounds or patterns during a solve. A problem is used by one solver at a time.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

namespace romopt::optim {

inline constexpr double kNlpInfinity = std::numeric_limits<double>::infinity();
/// Bounds at or beyond ±kNlpBoundInf are infinite.
inline constexpr double kNlpBoundInf = 1e19;
inline bool is_finite_bound(double b) { return b > -kNlpBoundInf && b < kNlpBoundInf; }

using VectorRef = Eigen::Ref<Eigen::VectorXd>;
using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;

/// A sparse pattern: entry k is (rows[k], cols[k]), 0-based.
struct SparsityPattern {
  std::vector<int> rows;
  std::vector<int> cols;
  int nnz() const { return static_cast<int>(rows.size()); }
  void add(int r, int c) {
    rows.push_back(r);
    cols.push_back(c);
  }
};

/// What the per-iteration callback sees.
struct NlpIteration {
  int iteration = 0;  ///< solver-defined (Ipopt: iteration; NLopt: objective evaluation)
  double f = 0.0;     ///< objective at the current iterate
  double inf_pr = 0.0;  ///< primal infeasibility (max constraint/bound violation, solver-scaled)
  double inf_du = std::numeric_limits<double>::quiet_NaN();  ///< dual infeasibility (NaN if n/a)
  /// The regularization the solver added to the Hessian at this iteration to correct its inertia
  /// (Ipopt: δw; 0: none), NaN if the solver does not say.
  double regularization = std::numeric_limits<double>::quiet_NaN();
};

class NlpProblem {
 public:
  virtual ~NlpProblem() = default;

  virtual int num_variables() const = 0;    ///< n
  virtual int num_constraints() const = 0;  ///< m

  /// Writes x_lb, x_ub (size n) and g_lb, g_ub (size m).
  virtual void bounds(VectorRef x_lb, VectorRef x_ub, VectorRef g_lb, VectorRef g_ub) const = 0;

  virtual bool objective(const ConstVectorRef& x, double& f) const = 0;
  virtual bool gradient(const ConstVectorRef& x, VectorRef grad) const = 0;       ///< size n
  virtual bool constraints(const ConstVectorRef& x, VectorRef g) const = 0;       ///< size m
  virtual SparsityPattern jacobian_structure() const = 0;
  virtual bool jacobian(const ConstVectorRef& x, VectorRef values) const = 0;     ///< size nnz

  /// Whether hessian() is implemented. Solvers fall back to quasi-Newton otherwise.
  virtual bool has_hessian() const { return false; }
  /// Lower-triangle pattern of ∇²L (row ≥ col).
  virtual SparsityPattern hessian_structure() const { return {}; }
  /// values of σ∇²f + Σ λ_i ∇²g_i in hessian_structure() order.
  virtual bool hessian(const ConstVectorRef& /*x*/, double /*sigma*/,
                       const ConstVectorRef& /*lambda*/, VectorRef /*values*/) const {
    return false;
  }

  /// Called once per solver iteration; return false to stop (status user_stop).
  virtual bool on_iteration(const NlpIteration& /*it*/) const { return true; }

  /// For messages.
  virtual std::string name() const { return "nlp"; }
};

/// Structural problems of `p` (sizes, pattern indices out of range or duplicated, Hessian entries
/// above the diagonal, lb > ub, NaN bounds). Empty when the problem is well formed.
std::vector<std::string> check_problem(const NlpProblem& p);

/// Bounds of `p` as vectors.
struct NlpBounds {
  Eigen::VectorXd x_lb, x_ub, g_lb, g_ub;
  explicit NlpBounds(const NlpProblem& p);
};

}  // namespace romopt::optim
