#include "romopt/modelopt/ift_sensitivity.h"

#include <Eigen/SparseCore>
#include <SuiteSparseQR.hpp>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <vector>

#include "romopt/optim/lagrangian_hessian_fd.h"
#include "romopt/optim/nlp_evaluator.h"

namespace romopt::modelopt {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

enum Side { kInactive, kEquality, kInequality };

Side classify(double v, double lb, double ub, double tol) {
  const bool fl = optim::is_finite_bound(lb), fu = optim::is_finite_bound(ub);
  if (fl && fu && lb == ub) return kEquality;
  const bool al = fl && std::abs(v - lb) <= tol * std::max(1.0, std::abs(lb));
  const bool au = fu && std::abs(v - ub) <= tol * std::max(1.0, std::abs(ub));
  return al || au ? kInequality : kInactive;
}

}  // namespace

struct IftSensitivity::Factor {
  cholmod_common cc;
  SuiteSparseQR_factorization<double>* qr = nullptr;
  Eigen::SparseMatrix<double> K;  // for residuals
  Factor() {
    cholmod_l_start(&cc);
    cc.print = 0;
  }
  ~Factor() {
    if (qr) SuiteSparseQR_free<double>(&qr, &cc);
    cholmod_l_finish(&cc);
  }
};

IftSensitivity::~IftSensitivity() = default;

IftSensitivity::IftSensitivity(const optim::NlpProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda_g,
                               const Eigen::VectorXd& lambda_x, const IftOptions& opt)
    : factor_(std::make_unique<Factor>()) {
  optim::NlpEvaluator ev(p);
  n_ = ev.n();
  m_ = ev.m();
  assert(x.size() == n_ && lambda_g.size() == m_ && lambda_x.size() == n_);
  const optim::NlpBounds b(p);
  Eigen::VectorXd g(m_);
  if (!ev.constraints(x.data(), g.data())) {
    ok_ = false;
    message_ = "IFT: " + ev.first_failure_message();
    return;
  }

  // Active set.
  row_index_.assign(m_, -1);
  col_index_.assign(n_, -1);
  int nf = 0, na = 0;
  for (int j = 0; j < n_; ++j) {
    const Side s = classify(x[j], b.x_lb[j], b.x_ub[j], opt.active_tol);
    if (s == kInactive) {
      col_index_[j] = nf++;
    } else {
      ++info_.active_bounds;
      if (std::abs(lambda_x[j]) < opt.weak_multiplier_tol) ++info_.weakly_active;
    }
  }
  for (int i = 0; i < m_; ++i) {
    const Side s = classify(g[i], b.g_lb[i], b.g_ub[i], opt.active_tol);
    if (s == kInactive) continue;
    ++na;
    if (s == kInequality) {
      ++info_.active_inequalities;
      if (std::abs(lambda_g[i]) < opt.weak_multiplier_tol) ++info_.weakly_active;
    }
  }
  info_.free_variables = nf;
  info_.active_rows = na;
  na = 0;
  for (int i = 0; i < m_; ++i)
    if (classify(g[i], b.g_lb[i], b.g_ub[i], opt.active_tol) != kInactive) row_index_[i] = nf + na++;

  // Hessian of the Lagrangian (σ = 1).
  auto t0 = std::chrono::steady_clock::now();
  optim::SparsityPattern hp;
  Eigen::VectorXd hv;
  if (p.has_hessian() && !opt.force_fd_hessian) {
    info_.hessian = "exact";
    hp = p.hessian_structure();
    hv.resize(hp.nnz());
    if (!ev.hessian(x.data(), 1.0, lambda_g.data(), hv.data())) {
      ok_ = false;
      message_ = "IFT: " + ev.first_failure_message();
      return;
    }
  } else {
    info_.hessian = "finite differences";
    optim::FdHessian h = optim::lagrangian_hessian_fd(p, x, 1.0, lambda_g, {.step = opt.hessian_step});
    if (!h.ok) {
      ok_ = false;
      message_ = "IFT: " + h.message;
      return;
    }
    info_.hessian_colors = h.colors;
    hp = std::move(h.pattern);
    hv = std::move(h.values);
  }
  info_.hessian_nnz = hp.nnz();
  info_.hessian_seconds = seconds_since(t0);

  // KKT matrix [H_FF J_AFᵀ; J_AF 0].
  t0 = std::chrono::steady_clock::now();
  const int size = nf + info_.active_rows;
  info_.kkt_size = size;
  std::vector<Eigen::Triplet<double>> trip;
  for (int k = 0; k < hp.nnz(); ++k) {
    const int r = col_index_[hp.rows[k]], c = col_index_[hp.cols[k]];
    if (r < 0 || c < 0 || hv[k] == 0.0) continue;
    trip.emplace_back(r, c, hv[k]);
    if (r != c) trip.emplace_back(c, r, hv[k]);
  }
  const optim::SparsityPattern jp = p.jacobian_structure();
  Eigen::VectorXd jv(jp.nnz());
  if (!ev.jacobian(x.data(), jv.data())) {
    ok_ = false;
    message_ = "IFT: " + ev.first_failure_message();
    return;
  }
  for (int k = 0; k < jp.nnz(); ++k) {
    const int a = row_index_[jp.rows[k]], c = col_index_[jp.cols[k]];
    if (a < 0 || c < 0 || jv[k] == 0.0) continue;
    trip.emplace_back(a, c, jv[k]);
    trip.emplace_back(c, a, jv[k]);
  }
  factor_->K.resize(size, size);
  factor_->K.setFromTriplets(trip.begin(), trip.end());
  factor_->K.makeCompressed();
  info_.kkt_nnz = static_cast<int>(factor_->K.nonZeros());
  if (size == 0) {
    info_.factor_seconds = seconds_since(t0);
    return;
  }

  // SuiteSparseQR of K (CHOLMOD's compressed-column form, 64-bit indices).
  cholmod_common* cc = &factor_->cc;
  const auto& K = factor_->K;
  cholmod_sparse* A = cholmod_l_allocate_sparse(size, size, K.nonZeros(), 1, 1, 0, CHOLMOD_REAL, cc);
  if (!A) {
    ok_ = false;
    message_ = "IFT: out of memory in CHOLMOD";
    return;
  }
  auto* Ap = static_cast<SuiteSparse_long*>(A->p);
  auto* Ai = static_cast<SuiteSparse_long*>(A->i);
  auto* Ax = static_cast<double*>(A->x);
  for (int c = 0; c <= size; ++c) Ap[c] = K.outerIndexPtr()[c];
  for (int k = 0; k < K.nonZeros(); ++k) {
    Ai[k] = K.innerIndexPtr()[k];
    Ax[k] = K.valuePtr()[k];
  }
  factor_->qr = SuiteSparseQR_factorize<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, A, cc);
  cholmod_l_free_sparse(&A, cc);
  if (!factor_->qr) {
    ok_ = false;
    message_ = "IFT: SuiteSparseQR factorization failed (status ";
    message_ += std::to_string(cc->status);
    message_ += ")";
    return;
  }
  info_.kkt_rank = static_cast<int>(factor_->qr->rank);
  info_.factor_seconds = seconds_since(t0);
}

Eigen::VectorXd IftSensitivity::solve(const Eigen::VectorXd& dgradL_dt, const Eigen::VectorXd& dg_dt,
                                      double* residual) const {
  if (!ok_) return {};
  assert(dgradL_dt.size() == n_ && dg_dt.size() == m_);
  const int size = info_.kkt_size;
  Eigen::VectorXd rhs(size);
  for (int j = 0; j < n_; ++j)
    if (col_index_[j] >= 0) rhs[col_index_[j]] = -dgradL_dt[j];
  for (int i = 0; i < m_; ++i)
    if (row_index_[i] >= 0) rhs[row_index_[i]] = -dg_dt[i];
  Eigen::VectorXd z = Eigen::VectorXd::Zero(size);
  if (size > 0) {
    cholmod_common* cc = &factor_->cc;
    cholmod_dense* B = cholmod_l_allocate_dense(size, 1, size, CHOLMOD_REAL, cc);
    if (!B) return {};
    std::copy(rhs.data(), rhs.data() + size, static_cast<double*>(B->x));
    cholmod_dense* Y = SuiteSparseQR_qmult<double>(SPQR_QTX, factor_->qr, B, cc);
    cholmod_dense* X = Y ? SuiteSparseQR_solve<double>(SPQR_RETX_EQUALS_B, factor_->qr, Y, cc) : nullptr;
    if (X) std::copy(static_cast<const double*>(X->x), static_cast<const double*>(X->x) + size, z.data());
    cholmod_l_free_dense(&B, cc);
    if (Y) cholmod_l_free_dense(&Y, cc);
    if (!X) return {};
    cholmod_l_free_dense(&X, cc);
  }
  if (residual) {
    const double scale = std::max(1.0, rhs.size() ? rhs.cwiseAbs().maxCoeff() : 0.0);
    *residual = size ? (factor_->K * z - rhs).cwiseAbs().maxCoeff() / scale : 0.0;
  }
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(n_);
  for (int j = 0; j < n_; ++j)
    if (col_index_[j] >= 0) dx[j] = z[col_index_[j]];
  return dx;
}

}  // namespace romopt::modelopt
