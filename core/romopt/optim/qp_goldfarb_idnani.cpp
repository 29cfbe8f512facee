#include "romopt/optim/qp_goldfarb_idnani.h"

#include <Eigen/Cholesky>
#include <Eigen/Householder>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <vector>

namespace romopt::optim {

// Notation (Goldfarb–Idnani): every constraint is written as nᵀx ≥ b, with multiplier u ≥ 0 for
// inequalities (any sign for equalities), stationarity H x + g = Σ u_j n_j over the active set.
// Internally constraints are numbered c = 0 .. nc-1: first the m_eq rows of A_eq, then the m_in
// rows of C, then the n bounds (when present). A two-sided row is used with a sign σ = +1 (its
// lower side: n = row, b = lower) or σ = −1 (its upper side: n = −row, b = −upper). Our
// convention λ (qp_problem.h) is then λ_c = −σ u.
struct GoldfarbIdnaniQp::Impl {
  int n = -1, m_eq = -1, m_in = -1, nb = -1, nc = 0;

  // Factorization of H.
  Eigen::MatrixXd H_cached;
  bool have_factor = false;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::MatrixXd J0;  // L⁻ᵀ (upper triangular), computed only when the dual iterations need it
  bool j0_valid = false;
  // Warm-start fast path: L⁻¹ N_W, overwritten by its Householder QR (R above the diagonal,
  // reflectors below), and the reflectors' coefficients.
  Eigen::MatrixXd NW;
  Eigen::VectorXd hcoef;

  // Active-set factorization: J = L⁻ᵀ Q (n × n), R upper triangular (top-left q × q used).
  Eigen::MatrixXd J, R;
  int q = 0;
  std::vector<int> act;           // active constraint indices, size n + 1
  std::vector<signed char> sgn;   // per constraint: 0 inactive, else the σ it is active with
  std::vector<unsigned char> eqlike;  // per constraint: an equality (always active)
  std::vector<unsigned char> skip;    // per constraint: never considered (dependent equality, zero row)

  Eigen::VectorXd x, x0, d, z, r, u, np, w, tmp, hh, work, cx, eq_norm, in_norm;

  const QpProblem* P = nullptr;
  GoldfarbIdnaniOptions opt;
  int iterations = 0;
  GoldfarbIdnaniStats* stats = nullptr;
  int failed_constraint = -1;

  void resize(int n_, int m_eq_, int m_in_, int nb_) {
    if (n_ == n && m_eq_ == m_eq && m_in_ == m_in && nb_ == nb) return;
    n = n_;
    m_eq = m_eq_;
    m_in = m_in_;
    nb = nb_;
    nc = m_eq + m_in + nb;
    H_cached.resize(n, n);
    have_factor = false;
    // (not llt = LLT(n): Eigen leaves a fresh LLT's status unset, and the assignment reads it;
    // factoring the identity sizes the storage and makes the status defined)
    llt.compute(Eigen::MatrixXd::Identity(n, n));
    J0.resize(n, n);
    j0_valid = false;
    NW.resize(n, n);
    hcoef.resize(n);
    J.resize(n, n);
    R.setZero(n, n);
    act.assign(n + 1, -1);
    sgn.assign(nc, 0);
    eqlike.assign(nc, 0);
    skip.assign(nc, 0);
    for (Eigen::VectorXd* v : {&x, &x0, &d, &z, &np, &tmp, &hh, &work}) v->setZero(n);
    r.setZero(n + 1);
    u.setZero(n + 1);
    w.setZero(n + 1);
    cx.setZero(m_in);
    eq_norm.setZero(m_eq);
    in_norm.setZero(m_in);
  }

  // ---- constraint access ----
  bool is_bound(int c) const { return c >= m_eq + m_in; }
  double lower(int c) const {
    if (c < m_eq) return P->b_eq[c];
    if (c < m_eq + m_in) return P->l_in[c - m_eq];
    return P->lx.size() ? P->lx[c - m_eq - m_in] : -kQpInfinity;
  }
  double upper(int c) const {
    if (c < m_eq) return P->b_eq[c];
    if (c < m_eq + m_in) return P->u_in[c - m_eq];
    return P->ux.size() ? P->ux[c - m_eq - m_in] : kQpInfinity;
  }
  double row_norm(int c) const {
    if (c < m_eq) return eq_norm[c];
    if (c < m_eq + m_in) return in_norm[c - m_eq];
    return 1.0;
  }
  double row_dot(int c, const Eigen::VectorXd& v) const {
    if (c < m_eq) return P->A_eq.row(c).dot(v);
    if (c < m_eq + m_in) return P->C.row(c - m_eq).dot(v);
    return v[c - m_eq - m_in];
  }
  // s = nᵀx − b for constraint c used with sign σ (≥ 0 when satisfied).
  double slack(int c, int sigma, const Eigen::VectorXd& v) const {
    return sigma > 0 ? row_dot(c, v) - lower(c) : upper(c) - row_dot(c, v);
  }
  double threshold(int c, double bound) const {
    const double nrm = row_norm(c);
    return opt.tolerance * (nrm + std::abs(bound));
  }
  // d = Jᵀ n for constraint c with sign σ.
  void compute_d(int c, int sigma) {
    if (is_bound(c)) {
      d = J.row(c - m_eq - m_in).transpose();
    } else {
      if (c < m_eq)
        np = P->A_eq.row(c).transpose();
      else
        np = P->C.row(c - m_eq).transpose();
      d.noalias() = J.transpose() * np;
    }
    if (sigma < 0) d = -d;
  }
  // Whether the d just computed is (numerically) in the span of the active normals.
  bool dependent() const {
    if (q >= n) return true;
    const double d2 = d.tail(n - q).norm();
    return d2 <= opt.dependency_tolerance * d.norm();
  }

  // ---- factorization updates ----
  // Adds constraint c (sign σ) whose d = Jᵀn was just computed and is not dependent.
  void add_factor(int c, int sigma) {
    const int m = n - q;
    double tau = 0.0, beta = 0.0;
    auto tail = d.tail(m);
    auto ess = hh.head(m - 1);
    tail.makeHouseholder(ess, tau, beta);
    auto J2 = J.rightCols(m);
    J2.applyHouseholderOnTheRight(ess, tau, work.data());
    R.col(q).head(q) = d.head(q);
    R(q, q) = beta;
    act[q] = c;
    sgn[c] = static_cast<signed char>(sigma);
    ++q;
  }

  // Drops the active constraint at position k; the multipliers u[k+1..q] (u[q]: the constraint
  // being added, if any) shift down by one.
  void drop_factor(int k) {
    sgn[act[k]] = 0;
    for (int j = k; j < q - 1; ++j) R.col(j).head(j + 2) = R.col(j + 1).head(j + 2);
    for (int j = k; j < q - 1; ++j) {
      const double a = R(j, j), b = R(j + 1, j);
      if (b == 0.0) continue;
      const double h = std::hypot(a, b);
      const double c = a / h, s = b / h;
      R(j, j) = h;
      R(j + 1, j) = 0.0;
      for (int col = j + 1; col < q - 1; ++col) {
        const double r1 = R(j, col), r2 = R(j + 1, col);
        R(j, col) = c * r1 + s * r2;
        R(j + 1, col) = -s * r1 + c * r2;
      }
      double* p1 = J.col(j).data();
      double* p2 = J.col(j + 1).data();
      for (int i = 0; i < n; ++i) {
        const double a1 = p1[i], a2 = p2[i];
        p1[i] = c * a1 + s * a2;
        p2[i] = -s * a1 + c * a2;
      }
    }
    for (int j = k; j < q; ++j) {
      act[j] = act[j + 1];
      u[j] = u[j + 1];
    }
    --q;
  }

  // x and u for the current active set taken as equalities: x = x0 + J1 R⁻ᵀ w, u = R⁻¹ R⁻ᵀ w,
  // w_j = b_j − n_jᵀ x0.
  void primal_dual_from_active_set() {
    for (int j = 0; j < q; ++j) {
      const int c = act[j];
      w[j] = -slack(c, sgn[c], x0);
    }
    if (q > 0) {
      auto wq = w.head(q);
      R.topLeftCorner(q, q).transpose().triangularView<Eigen::Lower>().solveInPlace(wq);
      x = x0;
      x.noalias() += J.leftCols(q) * wq;
      u.head(q) = wq;
      auto uq = u.head(q);
      R.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(uq);
    } else {
      x = x0;
    }
  }

  void ensure_J0() {
    if (j0_valid) return;
    J0.setIdentity();
    llt.matrixU().solveInPlace(J0);  // Lᵀ J0 = I
    j0_valid = true;
  }

  // Warm-start fast path, without the dual iterations' factorization J: takes the equalities and
  // the warm set as active, computes x and u from the QR of L⁻¹N_W, and returns true when that
  // is optimal (u ≥ 0 for inequalities, every other constraint satisfied). Then x, u, act, sgn, q
  // hold the solution. False (dependent rows, a negative multiplier, a violated constraint):
  // the caller resets and runs the general warm start.
  bool warm_fast_path(const QpWarmStart& warm) {
    q = 0;
    for (int c = 0; c < nc; ++c) {
      if (!eqlike[c] || skip[c]) continue;
      if (q >= n) return false;
      act[q++] = c;
      sgn[c] = 1;
    }
    auto push_warm = [&](int c, QpBound b) {
      if (b != QpBound::kLower && b != QpBound::kUpper) return true;
      if (eqlike[c] || skip[c] || sgn[c] != 0) return true;
      const int sigma = b == QpBound::kLower ? 1 : -1;
      if (!std::isfinite(sigma > 0 ? lower(c) : upper(c))) return true;
      if (q >= n) return false;
      act[q++] = c;
      sgn[c] = static_cast<signed char>(sigma);
      return true;
    };
    for (size_t i = 0; i < warm.active_set.in.size(); ++i)
      if (!push_warm(m_eq + static_cast<int>(i), warm.active_set.in[i])) return false;
    for (size_t j = 0; j < warm.active_set.x.size(); ++j)
      if (!push_warm(m_eq + m_in + static_cast<int>(j), warm.active_set.x[j])) return false;
    if (q == 0) {
      x = x0;
    } else {
      auto N = NW.leftCols(q);
      for (int j = 0; j < q; ++j) {
        const int c = act[j];
        auto col = N.col(j);
        if (c < m_eq) {
          col = P->A_eq.row(c).transpose();
        } else if (c < m_eq + m_in) {
          col = P->C.row(c - m_eq).transpose();
        } else {
          col.setZero();
          col[c - m_eq - m_in] = 1.0;
        }
        if (sgn[c] < 0) col = -col;
      }
      llt.matrixL().solveInPlace(N);  // L⁻¹ N_W
      for (int k = 0; k < q; ++k) {
        const double norm = N.col(k).tail(n - k).norm();  // = ‖L⁻¹n_k‖ minus the part in span
        const double full = N.col(k).norm();
        double beta = 0.0;
        N.col(k).tail(n - k).makeHouseholderInPlace(hcoef[k], beta);
        if (!(std::abs(beta) > opt.dependency_tolerance * full) || norm == 0.0) return false;
        // Apply I − τ v vᵀ (v = [1; essential]) to the remaining columns, one column at a time
        // (contiguous; ~20% faster than Eigen's row-oriented applyHouseholderOnTheLeft here).
        const double tau = hcoef[k];
        if (tau != 0.0) {
          const int m = n - k - 1;
          Eigen::Map<const Eigen::VectorXd> v(N.col(k).data() + k + 1, m);
          for (int j = k + 1; j < q; ++j) {
            double* c = N.col(j).data() + k;
            Eigen::Map<Eigen::VectorXd> ct(c + 1, m);
            const double f = tau * (c[0] + v.dot(ct));
            c[0] -= f;
            ct -= f * v;
          }
        }
        N(k, k) = beta;
      }
      // y = R⁻ᵀ w, u = R⁻¹ y, x = x0 + L⁻ᵀ Q [y; 0].
      for (int j = 0; j < q; ++j) w[j] = -slack(act[j], sgn[act[j]], x0);
      auto wq = w.head(q);
      N.topRows(q).triangularView<Eigen::Upper>().transpose().solveInPlace(wq);
      u.head(q) = wq;
      auto uq = u.head(q);
      N.topRows(q).triangularView<Eigen::Upper>().solveInPlace(uq);
      for (int j = 0; j < q; ++j)
        if (!eqlike[act[j]] && u[j] < 0.0) return false;
      tmp.head(q) = wq;
      tmp.tail(n - q).setZero();
      for (int k = q - 1; k >= 0; --k)
        tmp.tail(n - k).applyHouseholderOnTheLeft(N.col(k).tail(n - k - 1), hcoef[k], work.data());
      llt.matrixU().solveInPlace(tmp);
      x = x0 + tmp;
    }
    int sigma = 0;
    if (most_violated(&sigma) >= 0) return false;
    return true;
  }

  enum class Outcome { kAdded, kSkipped, kInfeasible, kIterationLimit };

  // One dual step sequence: makes constraint p (sign σ, violated or an equality) active,
  // dropping inequalities on the way as needed.
  Outcome add_with_steps(int p, int sigma) {
    u[q] = 0.0;
    for (;;) {
      compute_d(p, sigma);
      const bool dep = dependent();
      if (!dep) z.noalias() = J.rightCols(n - q) * d.tail(n - q);
      if (q > 0) {
        r.head(q) = d.head(q);
        auto rq = r.head(q);
        R.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(rq);
      }
      int k = -1;
      double t1 = kQpInfinity;
      for (int j = 0; j < q; ++j) {
        if (eqlike[act[j]] || !(r[j] > 0.0)) continue;
        const double ratio = u[j] / r[j];
        if (ratio < t1) {
          t1 = ratio;
          k = j;
        }
      }
      const double s_p = slack(p, sigma, x);
      if (dep) {
        if (k < 0) {
          const double bnd = sigma > 0 ? lower(p) : upper(p);
          if (eqlike[p] && std::abs(s_p) <= threshold(p, bnd)) {
            skip[p] = 1;
            return Outcome::kSkipped;
          }
          failed_constraint = p;
          return Outcome::kInfeasible;
        }
        if (iterations >= opt.max_iterations) return Outcome::kIterationLimit;
        for (int j = 0; j < q; ++j) u[j] -= t1 * r[j];
        u[q] += t1;
        u[k] = 0.0;
        drop_factor(k);
        ++iterations;
        ++stats->drops;
        continue;
      }
      const double d2sq = d.tail(n - q).squaredNorm();
      const double t2 = std::max(0.0, -s_p / d2sq);
      const bool full = t2 <= t1;
      const double t = full ? t2 : t1;
      if (!full && iterations >= opt.max_iterations) return Outcome::kIterationLimit;
      x += t * z;
      for (int j = 0; j < q; ++j) u[j] -= t * r[j];
      u[q] += t;
      if (full) {
        add_factor(p, sigma);
        ++stats->adds;
        return Outcome::kAdded;
      }
      u[k] = 0.0;
      drop_factor(k);
      ++iterations;
      ++stats->drops;
    }
  }

  // The most violated inactive inequality (scaled), or -1. Sets *sigma.
  int most_violated(int* sigma) {
    int best = -1;
    double best_v = 0.0;
    if (m_in > 0) cx.noalias() = P->C * x;
    for (int i = 0; i < m_in; ++i) {
      const int c = m_eq + i;
      if (sgn[c] != 0 || eqlike[c] || skip[c]) continue;
      const double nrm = in_norm[i];
      const double lo = P->l_in[i], up = P->u_in[i];
      const double vl = lo - cx[i], vu = cx[i] - up;
      if (vl > opt.tolerance * (nrm + std::abs(lo))) {
        const double v = vl / nrm;
        if (v > best_v) { best_v = v; best = c; *sigma = 1; }
      } else if (vu > opt.tolerance * (nrm + std::abs(up))) {
        const double v = vu / nrm;
        if (v > best_v) { best_v = v; best = c; *sigma = -1; }
      }
    }
    for (int j = 0; j < nb; ++j) {
      const int c = m_eq + m_in + j;
      if (sgn[c] != 0 || eqlike[c]) continue;
      const double lo = P->lx[j], up = P->ux[j];
      const double vl = lo - x[j], vu = x[j] - up;
      if (vl > opt.tolerance * (1.0 + std::abs(lo))) {
        if (vl > best_v) { best_v = vl; best = c; *sigma = 1; }
      } else if (vu > opt.tolerance * (1.0 + std::abs(up))) {
        if (vu > best_v) { best_v = vu; best = c; *sigma = -1; }
      }
    }
    return best;
  }

  // ---- the phases of a solve (solve_into) ----

  /// Zero rows are skipped, or the QP is infeasible when their bounds exclude 0 (the message);
  /// every constraint's equality flag. "" when consistent.
  std::string mark_rows() {
    std::fill(sgn.begin(), sgn.end(), 0);
    for (int c = 0; c < nc; ++c) {
      skip[c] = 0;
      eqlike[c] = lower(c) == upper(c);
      if (row_norm(c) == 0.0) {
        // 0 must lie in [lower, upper].
        const double lo = lower(c), up = upper(c);
        if (lo > opt.tolerance * (1.0 + std::abs(lo)) || up < -opt.tolerance * (1.0 + std::abs(up)))
          return "infeasible: " + describe(c) + " is a zero row whose bounds exclude 0";
        skip[c] = 1;
      }
    }
    return "";
  }

  /// From a warm active set: the equalities factored (dependent ones skipped), then the warm
  /// set's inequalities and bounds, then the most negative multiplier dropped until the set is
  /// dual feasible; a skipped equality the result violates makes the QP infeasible.
  QpStatus start_from_warm_set(const QpWarmStart& warm) {
    for (int c = 0; c < nc; ++c) {
      if (!eqlike[c] || skip[c]) continue;
      compute_d(c, 1);
      if (dependent())
        skip[c] = 1;  // checked for consistency below
      else
        add_factor(c, 1);
    }
    auto try_warm = [&](int c, QpBound b) {
      if (b != QpBound::kLower && b != QpBound::kUpper) return;
      if (eqlike[c] || skip[c] || sgn[c] != 0) return;
      const int sigma = b == QpBound::kLower ? 1 : -1;
      if (!std::isfinite(sigma > 0 ? lower(c) : upper(c))) return;
      compute_d(c, sigma);
      if (dependent()) return;
      add_factor(c, sigma);
      ++stats->warm_factorized;
    };
    for (size_t i = 0; i < warm.active_set.in.size(); ++i) try_warm(m_eq + static_cast<int>(i), warm.active_set.in[i]);
    for (size_t j = 0; j < warm.active_set.x.size(); ++j)
      try_warm(m_eq + m_in + static_cast<int>(j), warm.active_set.x[j]);
    for (;;) {
      primal_dual_from_active_set();
      int k = -1;
      double umin = 0.0;
      for (int j = 0; j < q; ++j)
        if (!eqlike[act[j]] && u[j] < umin) {
          umin = u[j];
          k = j;
        }
      if (k < 0) break;
      drop_factor(k);
      ++iterations;
      ++stats->drops;
    }
    for (int c = 0; c < nc; ++c) {
      if (!eqlike[c] || !skip[c] || row_norm(c) == 0.0) continue;
      if (std::abs(slack(c, 1, x)) > threshold(c, lower(c))) {
        failed_constraint = c;
        return QpStatus::kInfeasible;
      }
    }
    return QpStatus::kSolved;
  }

  /// From the unconstrained minimum: the equalities added one by one with dual steps.
  QpStatus start_cold() {
    x = x0;
    for (int c = 0; c < nc; ++c) {
      if (!eqlike[c] || skip[c]) continue;
      const int sigma = slack(c, 1, x) > 0.0 ? -1 : 1;
      const Outcome o = add_with_steps(c, sigma);
      if (o == Outcome::kInfeasible) return QpStatus::kInfeasible;
      if (o == Outcome::kIterationLimit) return QpStatus::kIterationLimit;
    }
    return QpStatus::kSolved;
  }

  /// The dual iterations: the most violated constraint added until none is.
  QpStatus dual_iterations() {
    for (;;) {
      int sigma = 0;
      const int p = most_violated(&sigma);
      if (p < 0) return QpStatus::kSolved;
      if (iterations >= opt.max_iterations) return QpStatus::kIterationLimit;
      const Outcome o = add_with_steps(p, sigma);
      if (o == Outcome::kAdded) ++iterations;
      if (o == Outcome::kInfeasible) return QpStatus::kInfeasible;
      if (o == Outcome::kIterationLimit) return QpStatus::kIterationLimit;
    }
  }

  /// x, the multipliers (the interface's signs) and the active set into res; its objective,
  /// iterations and, unless solved, its message.
  void write_result(QpStatus status, QpResult& res) {
    res.x = x;
    for (int j = 0; j < q; ++j) {
      const int c = act[j];
      const double lam = -sgn[c] * u[j];
      if (c < m_eq) {
        res.lambda_eq[c] = lam;
      } else if (c < m_eq + m_in) {
        res.lambda_in[c - m_eq] = lam;
        res.active_set.in[c - m_eq] = eqlike[c] ? QpBound::kEquality : (sgn[c] > 0 ? QpBound::kLower : QpBound::kUpper);
      } else {
        res.lambda_x[c - m_eq - m_in] = lam;
        res.active_set.x[c - m_eq - m_in] =
            eqlike[c] ? QpBound::kEquality : (sgn[c] > 0 ? QpBound::kLower : QpBound::kUpper);
      }
    }
    for (int i = 0; i < m_in; ++i)
      if (eqlike[m_eq + i]) res.active_set.in[i] = QpBound::kEquality;
    for (int j = 0; j < nb; ++j)
      if (eqlike[m_eq + m_in + j]) res.active_set.x[j] = QpBound::kEquality;
    tmp.noalias() = P->H * x;
    res.objective = 0.5 * x.dot(tmp) + P->g.dot(x);
    res.iterations = iterations;
    if (status == QpStatus::kInfeasible) {
      res.message = "infeasible: " + (failed_constraint >= 0 ? describe(failed_constraint) : std::string("?")) +
                    " cannot be satisfied together with the active constraints";
    } else if (status == QpStatus::kIterationLimit) {
      std::ostringstream os;
      os << "iteration limit: " << opt.max_iterations << " active-set changes";
      res.message = os.str();
    }
  }

  std::string describe(int c) const {
    std::ostringstream os;
    if (c < m_eq)
      os << "equality row " << c << " (A_eq)";
    else if (c < m_eq + m_in)
      os << "inequality row " << c - m_eq << " (C)";
    else
      os << "bound on x[" << c - m_eq - m_in << "]";
    return os.str();
  }
};

GoldfarbIdnaniQp::GoldfarbIdnaniQp(const GoldfarbIdnaniOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {}
GoldfarbIdnaniQp::~GoldfarbIdnaniQp() = default;

QpSolverTraits GoldfarbIdnaniQp::traits() const {
  QpSolverTraits t;
  t.warm_start_reduces_iterations = true;
  t.requires_positive_definite = true;
  t.allocation_free = true;
  return t;
}

void GoldfarbIdnaniQp::reserve(int n, int m_eq, int m_in, bool bounds) {
  impl_->resize(n, m_eq, m_in, bounds ? n : 0);
}

namespace {

void size_result(QpResult& res, int n, int m_eq, int m_in, bool bounds) {
  res.x.resize(n);
  res.lambda_eq.resize(m_eq);
  res.lambda_in.resize(m_in);
  res.lambda_x.resize(n);
  res.active_set.in.resize(m_in);
  res.active_set.x.resize(bounds ? n : 0);
}

}  // namespace

void GoldfarbIdnaniQp::solve_into(const QpProblem& P, const QpWarmStart* warm, QpResult& res) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  stats_ = GoldfarbIdnaniStats{};
  res.iterations = 0;
  res.objective = 0.0;
  res.message.clear();
  auto finish = [&](QpStatus st) {
    res.status = st;
    res.solve_time_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  };

  {
    std::string err = P.check();
    if (!err.empty()) {
      res.x.setZero(P.g.size());
      res.lambda_eq.setZero(0);
      res.lambda_in.setZero(0);
      res.lambda_x.setZero(0);
      res.active_set.clear();
      res.message = "invalid QP: " + err;
      finish(QpStatus::kInvalidProblem);
      return;
    }
  }
  Impl& S = *impl_;
  const int n = P.num_variables(), m_eq = P.num_equalities(), m_in = P.num_inequalities();
  const bool bounds = P.has_bounds();
  const int nb = bounds ? n : 0;
  S.resize(n, m_eq, m_in, nb);
  S.P = &P;
  S.opt = options_;
  S.iterations = 0;
  S.stats = &stats_;
  S.failed_constraint = -1;
  size_result(res, n, m_eq, m_in, bounds);
  res.x.setZero();
  res.lambda_eq.setZero();
  res.lambda_in.setZero();
  res.lambda_x.setZero();
  std::fill(res.active_set.in.begin(), res.active_set.in.end(), QpBound::kInactive);
  std::fill(res.active_set.x.begin(), res.active_set.x.end(), QpBound::kInactive);

  // Bounds given as one side only (lx empty, ux given) are completed with infinities.
  auto lx_at = [&](int j) { return P.lx.size() ? P.lx[j] : -kQpInfinity; };
  auto ux_at = [&](int j) { return P.ux.size() ? P.ux[j] : kQpInfinity; };
  for (int i = 0; i < m_in; ++i)
    if (P.l_in[i] > P.u_in[i]) {
      std::ostringstream os;
      os << "inequality row " << i << ": l_in = " << P.l_in[i] << " > u_in = " << P.u_in[i];
      res.message = os.str();
      finish(QpStatus::kInfeasible);
      return;
    }
  for (int j = 0; j < nb; ++j)
    if (lx_at(j) > ux_at(j)) {
      std::ostringstream os;
      os << "bound on x[" << j << "]: lx = " << lx_at(j) << " > ux = " << ux_at(j);
      res.message = os.str();
      finish(QpStatus::kInfeasible);
      return;
    }

  // ---- factorize H (or reuse) ----
  if (n > 0 && options_.reuse_factorization && S.have_factor && S.H_cached == P.H) {
    stats_.factorization_reused = true;
  } else if (n > 0) {
    S.have_factor = false;
    S.llt.compute(P.H);
    double hmax = P.H.diagonal().cwiseAbs().maxCoeff();
    bool pd = S.llt.info() == Eigen::Success;
    if (pd) {
      const double pmin = S.llt.matrixLLT().diagonal().minCoeff();
      pd = pmin > 0.0 && pmin * pmin >= options_.min_pivot * hmax;
    }
    if (!pd) {
      res.message = "invalid QP: H is not positive definite (this solver needs a strictly convex QP)";
      finish(QpStatus::kInvalidProblem);
      return;
    }
    S.j0_valid = false;
    if (options_.reuse_factorization) {
      S.H_cached = P.H;
      S.have_factor = true;
    }
  }

  // ---- constraint bookkeeping ----
  for (int i = 0; i < m_eq; ++i) S.eq_norm[i] = P.A_eq.row(i).norm();
  for (int i = 0; i < m_in; ++i) S.in_norm[i] = P.C.row(i).norm();
  if (std::string why = S.mark_rows(); !why.empty()) {
    res.message = std::move(why);
    finish(QpStatus::kInfeasible);
    return;
  }
  if (n == 0) {
    res.objective = 0.0;
    finish(QpStatus::kSolved);
    return;
  }

  // Unconstrained minimum x0 = −H⁻¹g.
  S.x0 = -P.g;
  S.llt.solveInPlace(S.x0);
  S.q = 0;

  const bool use_warm = warm != nullptr &&
                        (warm->active_set.in.size() == static_cast<size_t>(m_in) || warm->active_set.in.empty()) &&
                        (warm->active_set.x.size() == static_cast<size_t>(nb) || warm->active_set.x.empty()) &&
                        warm->active_set.size() > 0;
  stats_.warm_started = use_warm;
  bool fast_done = false;
  if (use_warm && options_.warm_fast_path) {
    fast_done = S.warm_fast_path(*warm);
    stats_.warm_fast_path = fast_done;
    if (!fast_done) {
      std::fill(S.sgn.begin(), S.sgn.end(), 0);
      S.q = 0;
    }
  }
  if (!fast_done) {
    S.ensure_J0();
    S.J = S.J0;
  }
  QpStatus status = QpStatus::kSolved;
  if (fast_done) stats_.warm_factorized = S.q;
  else status = use_warm ? S.start_from_warm_set(*warm) : S.start_cold();
  if (status == QpStatus::kSolved) status = S.dual_iterations();
  // Clean x and u from the final factorization (removes drift of the updates).
  if (status == QpStatus::kSolved && !fast_done) S.primal_dual_from_active_set();
  S.write_result(status, res);
  finish(status);
}

}  // namespace romopt::optim
