#include "romopt/optim/kkt_multipliers.h"

#include <SuiteSparseQR.hpp>
#include <algorithm>
#include <cmath>
#include <vector>

#include "romopt/optim/nlp_evaluator.h"

namespace romopt::optim {

namespace {

enum State : int { kInactive = 0, kUpper = 1, kLower = -1, kEquality = 2 };

State classify(double v, double lb, double ub, double tol) {
  const bool fl = is_finite_bound(lb), fu = is_finite_bound(ub);
  if (fl && fu && lb == ub) return kEquality;
  const bool al = fl && std::abs(v - lb) <= tol * std::max(1.0, std::abs(lb));
  const bool au = fu && std::abs(v - ub) <= tol * std::max(1.0, std::abs(ub));
  if (al && au) return kEquality;  // both sides active (a narrow range): free sign
  if (au) return kUpper;
  if (al) return kLower;
  return kInactive;
}

/// Wrong-sign amount of a multiplier (≤ 0 when fine).
double wrong_sign(State s, double lambda) {
  if (s == kUpper) return -lambda;
  if (s == kLower) return lambda;
  return 0.0;
}

/// min ‖M y − b‖² + ε‖y‖² with M given as triplets (rows × cols) and √ε = 1e-9 · max|M|: the
/// regularization makes the problem full rank, so a rank-deficient M (linearly dependent
/// active constraints) gets the minimum-norm multipliers; for full-rank M the bias is
/// O(1e-18 / σ_min²). Solved by SuiteSparseQR on the stacked matrix [M; √ε I].
bool sparse_lsq(int rows, int cols, const std::vector<SuiteSparse_long>& ti_in,
                const std::vector<SuiteSparse_long>& tj_in, const std::vector<double>& tx_in,
                const Eigen::VectorXd& b_in, Eigen::VectorXd& y, std::string& message) {
  y = Eigen::VectorXd::Zero(cols);
  if (rows == 0 || cols == 0 || tx_in.empty()) return true;
  double mmax = 0;
  for (double v : tx_in) mmax = std::max(mmax, std::abs(v));
  const double reg = 1e-9 * mmax;
  std::vector<SuiteSparse_long> ti = ti_in, tj = tj_in;
  std::vector<double> tx = tx_in;
  for (int j = 0; j < cols; ++j) {
    ti.push_back(rows + j);
    tj.push_back(j);
    tx.push_back(reg);
  }
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows + cols);
  b.head(rows) = b_in;
  rows += cols;
  cholmod_common cc;
  cholmod_l_start(&cc);
  cc.print = 0;
  bool ok = false;
  cholmod_triplet* T = cholmod_l_allocate_triplet(rows, cols, tx.size(), 0, CHOLMOD_REAL, &cc);
  cholmod_sparse* A = nullptr;
  cholmod_dense* B = nullptr;
  cholmod_dense* X = nullptr;
  if (T) {
    auto* Ti = static_cast<SuiteSparse_long*>(T->i);
    auto* Tj = static_cast<SuiteSparse_long*>(T->j);
    auto* Tx = static_cast<double*>(T->x);
    for (std::size_t k = 0; k < tx.size(); ++k) {
      Ti[k] = ti[k];
      Tj[k] = tj[k];
      Tx[k] = tx[k];
    }
    T->nnz = tx.size();
    A = cholmod_l_triplet_to_sparse(T, tx.size(), &cc);
    B = cholmod_l_zeros(rows, 1, CHOLMOD_REAL, &cc);
  }
  if (A && B) {
    auto* Bx = static_cast<double*>(B->x);
    for (int i = 0; i < rows; ++i) Bx[i] = b[i];
    X = SuiteSparseQR_min2norm<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, A, B, &cc);
    if (X) {
      const auto* Xx = static_cast<const double*>(X->x);
      for (int j = 0; j < cols; ++j) y[j] = Xx[j];
      ok = y.allFinite();
      if (!ok) message = "least-squares solution is not finite";
    } else {
      message = "SuiteSparseQR failed (status " + std::to_string(cc.status) + ")";
    }
  } else {
    message = "out of memory in CHOLMOD";
  }
  if (X) cholmod_l_free_dense(&X, &cc);
  if (B) cholmod_l_free_dense(&B, &cc);
  if (A) cholmod_l_free_sparse(&A, &cc);
  if (T) cholmod_l_free_triplet(&T, &cc);
  cholmod_l_finish(&cc);
  return ok;
}

}  // namespace

double kkt_stationarity(const Eigen::VectorXd& grad_f, const SparsityPattern& jac,
                        const Eigen::VectorXd& jac_values, const Eigen::VectorXd& lambda_g,
                        const Eigen::VectorXd& lambda_x) {
  Eigen::VectorXd r = grad_f;
  for (int k = 0; k < jac.nnz(); ++k) r[jac.cols[k]] += jac_values[k] * lambda_g[jac.rows[k]];
  if (lambda_x.size() == r.size()) r += lambda_x;
  return r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
}

KktMultipliers recover_kkt_multipliers(const Eigen::VectorXd& x, const Eigen::VectorXd& grad_f,
                                       const Eigen::VectorXd& g, const SparsityPattern& jac,
                                       const Eigen::VectorXd& jac_values, const NlpBounds& bounds,
                                       const KktRecoveryOptions& opt) {
  const int n = static_cast<int>(x.size()), m = static_cast<int>(g.size());
  std::vector<State> sg(m), sx(n);
  for (int i = 0; i < m; ++i) sg[i] = classify(g[i], bounds.g_lb[i], bounds.g_ub[i], opt.active_tol);
  for (int j = 0; j < n; ++j) sx[j] = classify(x[j], bounds.x_lb[j], bounds.x_ub[j], opt.active_tol);

  KktMultipliers out;
  out.lambda_g = Eigen::VectorXd::Zero(m);
  out.lambda_x = Eigen::VectorXd::Zero(n);
  std::vector<int> row_index(m), col_index(n);
  std::vector<SuiteSparse_long> ti, tj;
  std::vector<double> tx;
  for (;;) {
    // Unknowns: active rows. Equations: free variables.
    int na = 0, nf = 0;
    for (int i = 0; i < m; ++i) row_index[i] = sg[i] != kInactive ? na++ : -1;
    for (int j = 0; j < n; ++j) col_index[j] = sx[j] == kInactive ? nf++ : -1;
    ti.clear();
    tj.clear();
    tx.clear();
    for (int k = 0; k < jac.nnz(); ++k) {
      const int a = row_index[jac.rows[k]], f = col_index[jac.cols[k]];
      if (a >= 0 && f >= 0 && jac_values[k] != 0.0) {
        ti.push_back(f);
        tj.push_back(a);
        tx.push_back(jac_values[k]);
      }
    }
    Eigen::VectorXd b(nf);
    for (int j = 0; j < n; ++j)
      if (col_index[j] >= 0) b[col_index[j]] = -grad_f[j];
    Eigen::VectorXd y;
    if (!sparse_lsq(nf, na, ti, tj, tx, b, y, out.message)) {
      out.ok = false;
      break;
    }
    out.lambda_g.setZero();
    for (int i = 0; i < m; ++i)
      if (row_index[i] >= 0) out.lambda_g[i] = y[row_index[i]];
    Eigen::VectorXd r = grad_f;
    for (int k = 0; k < jac.nnz(); ++k)
      r[jac.cols[k]] += jac_values[k] * out.lambda_g[jac.rows[k]];
    out.lambda_x.setZero();
    for (int j = 0; j < n; ++j)
      if (sx[j] != kInactive) out.lambda_x[j] = -r[j];

    // Drop the worst wrong-signed multiplier, if any.
    double worst = opt.sign_tol;
    int wi = -1;
    bool is_row = false;
    for (int i = 0; i < m; ++i) {
      const double w = wrong_sign(sg[i], out.lambda_g[i]);
      if (w > worst) worst = w, wi = i, is_row = true;
    }
    for (int j = 0; j < n; ++j) {
      const double w = wrong_sign(sx[j], out.lambda_x[j]);
      if (w > worst) worst = w, wi = j, is_row = false;
    }
    if (wi < 0 || out.drops >= opt.max_drops) break;
    (is_row ? sg[wi] : sx[wi]) = kInactive;
    ++out.drops;
  }
  out.active_constraints = static_cast<int>(std::count_if(sg.begin(), sg.end(), [](State s) { return s != kInactive; }));
  out.active_bounds = static_cast<int>(std::count_if(sx.begin(), sx.end(), [](State s) { return s != kInactive; }));
  out.stationarity = kkt_stationarity(grad_f, jac, jac_values, out.lambda_g, out.lambda_x);
  return out;
}

KktMultipliers recover_kkt_multipliers(const NlpProblem& p, const Eigen::VectorXd& x,
                                       const KktRecoveryOptions& options) {
  NlpEvaluator ev(p);
  Eigen::VectorXd grad(ev.n()), g(ev.m()), jv(ev.jac_nnz());
  if (!ev.gradient(x.data(), grad.data()) || !ev.constraints(x.data(), g.data()) ||
      !ev.jacobian(x.data(), jv.data())) {
    KktMultipliers out;
    out.ok = false;
    out.lambda_g = Eigen::VectorXd::Zero(ev.m());
    out.lambda_x = Eigen::VectorXd::Zero(ev.n());
    out.message = "cannot recover multipliers: " + ev.first_failure_message();
    return out;
  }
  return recover_kkt_multipliers(x, grad, g, p.jacobian_structure(), jv, NlpBounds(p), options);
}

}  // namespace romopt::optim
