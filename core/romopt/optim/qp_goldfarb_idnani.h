#pragma once
// Dense Goldfarb–Idnani dual active-set QP solver (D. Goldfarb, A. Idnani, "A numerically stable
// dual method for solving strictly convex quadratic programs", Math. Programming 27, 1983).
//
// Requires H positive definite. Keeps H = L Lᵀ and the factorization L⁻¹ N = Q [R; 0] of the
// active constraint normals N in the form J = L⁻ᵀ Q and R (upper triangular). Adding a
// constraint applies one Householder reflection to J; dropping one restores R with Givens
// rotations. The Cholesky factor (and L⁻ᵀ) is reused while H is unchanged (compared entrywise).
//
// Warm start: the given active set (plus all equalities) is first tried as it is: x and the
// multipliers are computed from a Householder QR of L⁻¹N_W; when they are optimal that is the
// answer (0 iterations, no J formed). Otherwise the set is factorized into J and R directly,
// constraints with negative multipliers are dropped until the set is dual feasible, and the dual
// iterations continue from there. After a small change of the problem the warm set is usually
// optimal or nearly so: few or no iterations.
//
// `iterations` counts active-set changes (adds and drops) relative to the starting set (the
// equalities, plus the warm set when given). All workspace is allocated on the first solve of a
// size (or by reserve()); repeated solve_into() calls of the same size do not allocate unless a
// message must be written (failures).
//
// This class is the `active_set_qp` plugin's implementation; code in core may also use it
// directly.
#include <memory>

#include "romopt/optim/qp_solver.h"

namespace romopt::optim {

struct GoldfarbIdnaniOptions {
  /// Most active-set changes per solve before kIterationLimit.
  int max_iterations = 1000;
  /// A constraint counts as violated when its violation, divided by the norm of its row, exceeds
  /// tolerance · (1 + |bound| / ‖row‖).
  double tolerance = 1e-10;
  /// A constraint is linearly dependent on the active ones when the part of L⁻¹n outside their
  /// span is below dependency_tolerance · ‖L⁻¹n‖.
  double dependency_tolerance = 1e-11;
  /// H is "not positive definite" when a Cholesky pivot² < min_pivot · max |H_ii|.
  double min_pivot = 1e-14;
  /// Reuse the factorization of H when H is entrywise equal to the previous solve's.
  bool reuse_factorization = true;
  /// With a warm start, first try the warm set directly (QR of L⁻¹N_W, no dual iterations); when
  /// it is optimal, that is the answer. Faster when warm sets are usually right (control loops).
  bool warm_fast_path = true;
};

/// Counters of the last solve, for tests and benchmarks.
struct GoldfarbIdnaniStats {
  int adds = 0;               ///< constraints added by dual steps (equalities included)
  int drops = 0;              ///< constraints dropped (dual steps and warm-start repair)
  int warm_factorized = 0;    ///< warm-start constraints factorized directly (not counted as iterations)
  bool factorization_reused = false;
  bool warm_started = false;  ///< a warm start of the right size was given and used
  bool warm_fast_path = false;  ///< the warm set was optimal as given (see GoldfarbIdnaniOptions)
};

class GoldfarbIdnaniQp final : public QpSolver {
 public:
  explicit GoldfarbIdnaniQp(const GoldfarbIdnaniOptions& options = {});
  ~GoldfarbIdnaniQp() override;
  GoldfarbIdnaniQp(const GoldfarbIdnaniQp&) = delete;
  GoldfarbIdnaniQp& operator=(const GoldfarbIdnaniQp&) = delete;

  using QpSolver::solve;
  void solve_into(const QpProblem& problem, const QpWarmStart* warm, QpResult& result) override;
  QpSolverTraits traits() const override;

  const GoldfarbIdnaniOptions& options() const { return options_; }
  void set_options(const GoldfarbIdnaniOptions& o) { options_ = o; }
  /// Allocates the workspace for problems of this size now (else the first solve does).
  void reserve(int n, int m_eq, int m_in, bool bounds = true);
  const GoldfarbIdnaniStats& last_stats() const { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  GoldfarbIdnaniOptions options_;
  GoldfarbIdnaniStats stats_;
};

}  // namespace romopt::optim
