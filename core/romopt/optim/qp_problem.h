#pragma once
// Dense convex quadratic programs, for controllers and planners (one QP per control tick).
//
//   minimize    ½ xᵀ H x + gᵀ x
//   subject to  A_eq x = b_eq                 (m_eq rows)
//               l_in ≤ C x ≤ u_in             (m_in rows; either side may be ±infinity;
//                                              l_in[i] == u_in[i] makes row i an equality)
//               lx ≤ x ≤ ux                   (either side may be ±infinity; lx/ux may also be
//                                              empty = no bounds at all)
//
// Multiplier sign convention (the same as the NLP layer, romopt/optim/nlp_*.h):
//   Lagrangian  L = f(x) + λ_eqᵀ (A_eq x − b_eq) + λ_inᵀ (C x) + λ_xᵀ x   (+ constants)
//   stationarity  H x + g + A_eqᵀ λ_eq + Cᵀ λ_in + λ_x = 0
//   λ_in[i] > 0 only where row i is at its upper bound u_in[i], < 0 only at its lower bound
//   l_in[i], 0 where inactive; the same for λ_x[j] with ux[j] / lx[j]. λ_eq has either sign.
//   (For Ipopt this is λ_g and λ_x = z_U − z_L.)
#include <Eigen/Core>
#include <limits>
#include <string>

namespace romopt::optim {

/// Use for a missing side of a two-sided row or bound.
inline constexpr double kQpInfinity = std::numeric_limits<double>::infinity();

struct QpProblem {
  Eigen::MatrixXd H;     ///< n × n, symmetric (solvers read the lower triangle or all of it)
  Eigen::VectorXd g;     ///< n
  Eigen::MatrixXd A_eq;  ///< m_eq × n (may have 0 rows)
  Eigen::VectorXd b_eq;  ///< m_eq
  Eigen::MatrixXd C;     ///< m_in × n (may have 0 rows)
  Eigen::VectorXd l_in;  ///< m_in, −∞ allowed
  Eigen::VectorXd u_in;  ///< m_in, +∞ allowed
  Eigen::VectorXd lx;    ///< n, −∞ allowed; or size 0 (no bounds)
  Eigen::VectorXd ux;    ///< n, +∞ allowed; or size 0 (no bounds)

  QpProblem() = default;
  /// Sizes every member: H = 0, g = 0, A_eq = 0, b_eq = 0, C = 0, l_in = −∞, u_in = +∞,
  /// lx = −∞, ux = +∞. Call once and then fill in place (no reallocation on refills).
  QpProblem(int n, int m_eq, int m_in) { resize(n, m_eq, m_in); }
  void resize(int n, int m_eq, int m_in);

  int num_variables() const { return static_cast<int>(g.size()); }
  int num_equalities() const { return static_cast<int>(A_eq.rows()); }
  int num_inequalities() const { return static_cast<int>(C.rows()); }
  bool has_bounds() const { return lx.size() != 0 || ux.size() != 0; }

  /// "" when all sizes agree and no entry is NaN (infinite entries only in l_in/u_in/lx/ux, and
  /// never l = +∞ or u = −∞); else a description of the first problem found, e.g.
  /// "C has 3 columns, expected n = 4" or "H(2,1) is NaN". Does not check definiteness.
  std::string check() const;

  /// ½ xᵀ H x + gᵀ x.
  double objective(const Eigen::VectorXd& x) const;
};

}  // namespace romopt::optim
