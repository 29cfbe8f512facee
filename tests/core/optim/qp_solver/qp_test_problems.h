#pragma once
// Random strictly convex QPs with a known feasible point, and independent reference solutions,
// shared by the core QP tests and the qp_solver plugin conformance suite.
#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "romopt/optim/qp_problem.h"
#include "romopt/optim/qp_solver.h"

namespace romopt::optim::testing {

struct RandomQpSpec {
  int n = 5;
  int m_eq = 1;
  int m_in = 3;
  bool bounds = true;
  unsigned seed = 1;
  double pull = 3.0;        ///< size of g: larger → more active constraints
  double one_sided = 0.4;   ///< fraction of rows/bounds with one infinite side
  double equal_rows = 0.0;  ///< fraction of C rows with l == u
};

/// H = MᵀM/n + 0.5 I; every constraint holds at a random point xf, with random slack.
inline QpProblem random_qp(const RandomQpSpec& s) {
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = N01(rng);
    return m;
  };
  QpProblem p(s.n, s.m_eq, s.m_in);
  const Eigen::MatrixXd M = randn(s.n, s.n);
  p.H = M.transpose() * M / s.n + 0.5 * Eigen::MatrixXd::Identity(s.n, s.n);
  p.g = s.pull * randn(s.n, 1);
  const Eigen::VectorXd xf = randn(s.n, 1);
  p.A_eq = randn(s.m_eq, s.n);
  p.b_eq = p.A_eq * xf;
  p.C = randn(s.m_in, s.n);
  const Eigen::VectorXd cx = p.C * xf;
  for (int i = 0; i < s.m_in; ++i) {
    p.l_in[i] = cx[i] - 0.5 * U01(rng);
    p.u_in[i] = cx[i] + 0.5 * U01(rng);
    const double t = U01(rng);
    if (t < s.equal_rows) {
      p.l_in[i] = p.u_in[i] = cx[i];
    } else if (t < s.equal_rows + s.one_sided) {
      if (U01(rng) < 0.5) p.l_in[i] = -kQpInfinity; else p.u_in[i] = kQpInfinity;
    }
  }
  if (s.bounds) {
    for (int j = 0; j < s.n; ++j) {
      p.lx[j] = xf[j] - 0.5 * U01(rng);
      p.ux[j] = xf[j] + 0.5 * U01(rng);
      if (U01(rng) < s.one_sided) {
        if (U01(rng) < 0.5) p.lx[j] = -kQpInfinity; else p.ux[j] = kQpInfinity;
      }
    }
  } else {
    p.lx.resize(0);
    p.ux.resize(0);
  }
  return p;
}

/// One active constraint for a reference solve: the row (normal), its value b, and where its
/// multiplier goes (0: A_eq, 1: C, 2: bound) with its index.
struct ActiveRow {
  int type;
  int index;
};

struct Reference {
  bool ok = false;
  bool unique_multipliers = true;
  Eigen::VectorXd x, lambda_eq, lambda_in, lambda_x;
};

/// The KKT system of the equalities plus the given active rows/bounds (each at the side given):
/// K [x; λ] = rhs with K = [H Aᵀ; A 0], A the active rows in the order of `rows`.
struct ActiveSetKkt {
  std::vector<ActiveRow> rows;
  Eigen::MatrixXd K;
  Eigen::VectorXd rhs;
};

inline ActiveSetKkt active_set_kkt(const QpProblem& p, const QpActiveSet& as) {
  const int n = p.num_variables(), m_eq = p.num_equalities();
  ActiveSetKkt s;
  std::vector<ActiveRow>& rows = s.rows;
  for (int i = 0; i < m_eq; ++i) rows.push_back({0, i});
  for (int i = 0; i < static_cast<int>(as.in.size()); ++i)
    if (as.in[i] != QpBound::kInactive) rows.push_back({1, i});
  for (int j = 0; j < static_cast<int>(as.x.size()); ++j)
    if (as.x[j] != QpBound::kInactive) rows.push_back({2, j});
  const int m = static_cast<int>(rows.size());
  Eigen::MatrixXd& K = s.K;
  Eigen::VectorXd& rhs = s.rhs;
  K = Eigen::MatrixXd::Zero(n + m, n + m);
  rhs.resize(n + m);
  K.topLeftCorner(n, n) = p.H;
  rhs.head(n) = -p.g;
  for (int k = 0; k < m; ++k) {
    Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(n);
    double b = 0.0;
    const ActiveRow& r = rows[k];
    if (r.type == 0) {
      a = p.A_eq.row(r.index);
      b = p.b_eq[r.index];
    } else if (r.type == 1) {
      a = p.C.row(r.index);
      b = as.in[r.index] == QpBound::kUpper ? p.u_in[r.index] : p.l_in[r.index];
    } else {
      a[r.index] = 1.0;
      b = as.x[r.index] == QpBound::kUpper ? p.ux[r.index] : p.lx[r.index];
    }
    K.block(n + k, 0, 1, n) = a;
    K.block(0, n + k, n, 1) = a.transpose();
    rhs[n + k] = b;
  }
  return s;
}

/// Solves the equality-constrained QP of the equalities plus the given active rows/bounds
/// (each at the side given) with a full-pivot LU of the KKT matrix. ok = false when singular.
inline Reference solve_with_active_set(const QpProblem& p, const QpActiveSet& as) {
  const int n = p.num_variables(), m_eq = p.num_equalities(), m_in = p.num_inequalities();
  const ActiveSetKkt s = active_set_kkt(p, as);
  const std::vector<ActiveRow>& rows = s.rows;
  const Eigen::MatrixXd& K = s.K;
  const Eigen::VectorXd& rhs = s.rhs;
  const int m = static_cast<int>(rows.size());
  Reference ref;
  Eigen::VectorXd sol;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  if (lu.rank() == n + m) {
    sol = lu.solve(rhs);
  } else {
    // Dependent active rows: x is still unique; multipliers are not (minimum-norm ones).
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(K);
    sol = cod.solve(rhs);
    if ((K * sol - rhs).lpNorm<Eigen::Infinity>() > 1e-9) return ref;  // inconsistent
    ref.unique_multipliers = false;
  }
  ref.ok = true;
  ref.x = sol.head(n);
  ref.lambda_eq.setZero(m_eq);
  ref.lambda_in.setZero(m_in);
  ref.lambda_x.setZero(n);
  for (int k = 0; k < m; ++k) {
    const ActiveRow& r = rows[k];
    (r.type == 0 ? ref.lambda_eq : r.type == 1 ? ref.lambda_in : ref.lambda_x)[r.index] =
        sol[n + k];
  }
  return ref;
}

}  // namespace romopt::optim::testing
