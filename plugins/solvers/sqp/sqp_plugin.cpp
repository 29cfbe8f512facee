// Plugin `sqp` (kind nlp_solver): a dense line-search SQP method for SMALL nonlinear programs
// (tens to a few hundred variables; the ROM planner's 94-variable NLP re-solved every 10 ms),
// without an interior-point solver's per-call set-up. Not for the large sparse trajectory
// optimization NLPs (dense n × n Hessian and m × n Jacobian, O(n³) QP factorizations).
//
// Iteration k at (x, λ_g, λ_x):
//   QP   min ½ dᵀ B d + ∇fᵀ d   s.t.  g_lb − g ≤ J d ≤ g_ub − g,  x_lb − x ≤ d ≤ x_ub − x,
//   solved by core's Goldfarb–Idnani dual active-set solver (romopt/optim/qp_goldfarb_idnani.h),
//   warm-started from the previous QP's active set (the first QP of a solve: from the signs of
//   the start's multipliers, so a primal-dual warm start also warm-starts the active set).
//   B: the exact Lagrangian Hessian W = ∇²f + Σ λ_i ∇²g_i when the problem provides one, made
//   positive definite for the QP solver by (1) adding ρ J_eᵀ J_e over the equality rows — on the
//   QP's feasible set this term is constant, so the step is unchanged and only the equality
//   multipliers shift by ρ J_e d, corrected exactly — and a unit curvature on variables fixed by
//   equal bounds; (2) if B is still not positive definite (W indefinite on the null space), δ I
//   with δ = 1e-8 · scale, ×10 until the QP solver accepts it and the step is at most
//   max_step · (1 + ‖x‖∞) (a trust-region-like safeguard where the curvature is too small, e.g.
//   a linear objective with zero multipliers; details.max_regularization).
//   Without a problem Hessian: damped BFGS (Powell's damping) on the Lagrangian.
//   Multipliers: the QP's (the same sign convention as the NLP interface: ∇f + Jᵀλ_g + λ_x = 0,
//   λ > 0 at an upper bound), λ ← λ + α (λ_QP − λ).
//   Globalization: ℓ1 merit f + ν Σ viol_i (bounds are kept exactly), ν ≥ 1.1 ‖λ_QP‖∞;
//   backtracking (Armijo, halving) with one second-order correction when the full step is
//   rejected (against the Maratos effect).
//   Inconsistent QP (kInfeasible): an elastic QP (slacks v, w ≥ 0 on every row, penalty ν_e,
//   ×10 until the linearized violation drops by 10 % or ν_e = 1e10); when it cannot reduce the
//   linearized violation at all and its step is zero, the point is a stationary point of the
//   violation: kInfeasible.
// Convergence (Ipopt's scaled test): max violation ≤ constr_viol_tol, ‖∇f + Jᵀλ_g + λ_x‖∞ / s_d
// ≤ tol and complementarity / s_d ≤ tol, s_d = max(100, ‖λ‖₁ / (m + n)) / 100. An evaluation
// failure (false, throw, NaN) anywhere is kEvaluationError naming it (no step-back recovery).
// Workspace is kept between solves of the same size (no allocation per iteration after the first
// solve apart from the returned NlpResult and messages).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "romopt/common/error.h"
#include "romopt/optim/nlp_evaluator.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/optim/qp_goldfarb_idnani.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace romopt::plugins::sqp_solver {
namespace {

using namespace romopt::optim;
using romopt::plugin::above;
using romopt::plugin::at_least;
using romopt::plugin::OptionType;
using Clock = std::chrono::steady_clock;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct SqpOptions {
  double tol = 1e-8;
  double constr_viol_tol = 1e-8;
  int max_iter = 200;
  int print_level = 0;
  double time_limit = 0.0;  ///< seconds, 0: none
  int max_line_search = 40;
  bool second_order_correction = true;
  double eq_regularization = 1.0;  ///< ρ relative to max(1, max |W_ii|)
  int qp_max_iterations = 1000;
  double max_step = 10.0;  ///< ‖d‖∞ ≤ max_step · (1 + ‖x‖∞), else more regularization
};

constexpr double kArmijo = 1e-4;
constexpr double kElasticPenaltyMax = 1e10;

class SqpSolver : public NlpSolver {
 public:
  explicit SqpSolver(const SqpOptions& o) : o_(o) {
    GoldfarbIdnaniOptions q;
    q.max_iterations = o.qp_max_iterations;
    qp_.set_options(q);
    qp_el_.set_options(q);
  }
  std::string name() const override { return "sqp"; }
  std::vector<ProblemClass> supported_classes() const override {
    return {ProblemClass::kUnconstrained, ProblemClass::kBounds,         ProblemClass::kEqualities,
            ProblemClass::kInequalities,  ProblemClass::kDegenerate,     ProblemClass::kInfeasible,
            ProblemClass::kEvaluationErrors, ProblemClass::kWarmStart,   ProblemClass::kExactHessian};
  }
  NlpResult solve(const NlpProblem& problem, const NlpStart& start) override;

 private:
  void resize(int n, int m);
  /// Solves qpp_ with H = Hbase_ + δI, raising δ until positive definite. False: QP failed
  /// (qr_.status says how).
  bool solve_qp(const QpWarmStart* warm, double scale, double max_step);
  bool solve_elastic(double nu_e, double scale);
  double lin_violation(const VectorXd& d) const;  ///< Σ viol of g + J d

  /// The optimality measures at (x, λ) (Ipopt's scaled test; see the file comment).
  struct Measures {
    double vmax = 0, viol1 = 0, stat = 0, compl_ = 0, s_d = 1;
  };
  /// What one iteration's QP gave: a step (d_, lg_new_, lx_new_), or why none.
  enum class StepKind { kQp, kElastic, kStationaryInfeasible, kElasticFailed, kQpFailed };

  /// x from the start projected on the bounds, the multipliers, the equality and fixed sets, the
  /// equality rows' Jacobian entries and the first evaluations. False: an evaluation failed.
  bool initialize(const NlpStart& start);
  /// The QP's first active set from the start's multipliers (nullptr: none, a cold start).
  QpWarmStart* warm_active_set(const NlpStart& start);
  /// Σ and max of the row violations of gv (bounds are kept exactly).
  double violation(const VectorXd& gv, double* vmax) const;
  Measures measure();
  void fill(NlpResult& r, const Measures& ms) const;
  /// Hbase_ for this iterate: the exact Hessian made positive definite on the equality rows'
  /// span (ρ J_eᵀ J_e) and on fixed variables, or the BFGS matrix. False: an evaluation failed.
  bool qp_hessian(double& scale, double& rho);
  /// The QP's row and variable bounds at x.
  void qp_bounds();
  /// Solves the QP (or, when inconsistent, the elastic QP) into d_, lg_new_, lx_new_; lin_viol
  /// is the linearized violation after the step; msg the failure's.
  StepKind qp_step(const Measures& ms, double scale, double& lin_viol, std::string& msg);
  /// The ℓ1 merit's backtracking from d_ (with one second-order correction): 1 accepted (xt_,
  /// gt_, ft hold the new point, alpha its step), 0 no decrease, −1 an evaluation failed.
  int line_search(bool elastic, double rho, double D, double phi0, double& alpha, double& ft);
  /// Damped BFGS (Powell) on the Lagrangian after the step s_, from the gradient gl_old_.
  void bfgs_update(int k);

  SqpOptions o_;
  int n_ = -1, m_ = -1;
  // One solve's problem structure and progress.
  std::optional<NlpEvaluator> ev_;
  SparsityPattern jp_, hp_;
  bool exact_ = false;
  std::vector<std::vector<int>> eq_entries_;  ///< per equality row, its Jacobian entries
  double f_ = 0.0, nu_ = 0.0, nu_e_ = 0.0;
  int qp_iterations_ = 0, backtracks_ = 0, soc_accepted_ = 0, elastic_iterations_ = 0;
  QpWarmStart* warm_ptr_ = nullptr;
  GoldfarbIdnaniQp qp_, qp_el_;
  QpProblem qpp_, qpel_;
  QpResult qr_, qr_el_, qr_soc_;
  QpWarmStart warm_;
  MatrixXd J_, B_, Hbase_;
  VectorXd x_, grad_, g_, jv_, hv_, lg_, lx_, lg_new_, lx_new_, d_, xt_, gt_, stat_, gl_old_, s_, yv_, Bs_;
  NlpBounds* bounds_ = nullptr;
  std::vector<char> eq_, fixed_;
  double max_reg_ = 0.0;
};

void SqpSolver::resize(int n, int m) {
  if (n == n_ && m == m_) return;
  n_ = n, m_ = m;
  qpp_.resize(n, 0, m);
  J_.setZero(m, n);
  B_.setZero(n, n);
  Hbase_.setZero(n, n);
  for (VectorXd* v : {&x_, &grad_, &lx_, &lx_new_, &d_, &xt_, &stat_, &gl_old_, &s_, &yv_, &Bs_}) v->setZero(n);
  for (VectorXd* v : {&g_, &lg_, &lg_new_, &gt_}) v->setZero(m);
  warm_ = QpWarmStart{};
}

bool SqpSolver::solve_qp(const QpWarmStart* warm, double scale, double max_step) {
  double delta = 0.0;
  for (int attempt = 0; attempt < 24; ++attempt) {
    qpp_.H = Hbase_;
    if (delta > 0) qpp_.H.diagonal().array() += delta;
    qp_.solve_into(qpp_, warm, qr_);
    const bool not_pd = qr_.status == QpStatus::kInvalidProblem &&
                        qr_.message.find("positive definite") != std::string::npos;
    // A step beyond max_step: too little curvature (e.g. on the null space of a linear
    // objective): more regularization, like a trust region.
    const bool too_long = qr_.ok() && qr_.x.size() && qr_.x.cwiseAbs().maxCoeff() > max_step;
    if (!not_pd && !too_long) {
      max_reg_ = std::max(max_reg_, delta);
      return qr_.ok();
    }
    delta = delta == 0.0 ? 1e-8 * scale : delta * 10.0;
  }
  return qr_.ok();
}

double SqpSolver::lin_violation(const VectorXd& d) const {
  double v = 0.0;
  for (int i = 0; i < m_; ++i) {
    const double gi = g_[i] + J_.row(i).dot(d);
    const double lb = bounds_->g_lb[i], ub = bounds_->g_ub[i];
    if (is_finite_bound(lb) && gi < lb) v += lb - gi;
    if (is_finite_bound(ub) && gi > ub) v += gi - ub;
  }
  return v;
}

bool SqpSolver::solve_elastic(double nu_e, double scale) {
  const int n = n_, m = m_, ne = n + 2 * m;
  if (qpel_.num_variables() != ne) qpel_.resize(ne, 0, m);
  qpel_.H.setZero();
  qpel_.H.topLeftCorner(n, n) = qpp_.H;
  qpel_.H.diagonal().tail(2 * m).setConstant(1e-6 * scale);
  qpel_.g.head(n) = qpp_.g;
  qpel_.g.tail(2 * m).setConstant(nu_e);
  qpel_.C.setZero();
  qpel_.C.leftCols(n) = J_;
  qpel_.C.middleCols(n, m).setIdentity();
  qpel_.C.rightCols(m) = -MatrixXd::Identity(m, m);
  qpel_.l_in = qpp_.l_in;
  qpel_.u_in = qpp_.u_in;
  qpel_.lx.head(n) = qpp_.lx;
  qpel_.ux.head(n) = qpp_.ux;
  qpel_.lx.tail(2 * m).setZero();
  qpel_.ux.tail(2 * m).setConstant(kQpInfinity);
  double delta = 0.0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    if (delta > 0) qpel_.H.diagonal().head(n).array() += delta;
    qp_el_.solve_into(qpel_, nullptr, qr_el_);
    if (qr_el_.status != QpStatus::kInvalidProblem ||
        qr_el_.message.find("positive definite") == std::string::npos)
      return qr_el_.ok();
    delta = delta == 0.0 ? 1e-8 * scale : delta * 10.0;
  }
  return false;
}

bool SqpSolver::initialize(const NlpStart& start) {
  const NlpBounds& b = *bounds_;
  const int n = n_, m = m_;
  jv_.resize(jp_.nnz());
  hv_.resize(hp_.nnz());
  max_reg_ = 0.0;
  eq_.assign(m, 0);
  fixed_.assign(n, 0);
  for (int i = 0; i < m; ++i) eq_[i] = is_finite_bound(b.g_lb[i]) && b.g_lb[i] == b.g_ub[i];
  for (int j = 0; j < n; ++j) fixed_[j] = is_finite_bound(b.x_lb[j]) && b.x_lb[j] == b.x_ub[j];
  eq_entries_.assign(m, {});
  for (int k = 0; k < jp_.nnz(); ++k)
    if (eq_[jp_.rows[k]]) eq_entries_[jp_.rows[k]].push_back(k);
  for (int j = 0; j < n; ++j) {
    double v = start.x0[j];
    if (is_finite_bound(b.x_lb[j])) v = std::max(v, b.x_lb[j]);
    if (is_finite_bound(b.x_ub[j])) v = std::min(v, b.x_ub[j]);
    x_[j] = v;
  }
  lg_.setZero();
  lx_.setZero();
  if (start.lambda_g.size() == m) lg_ = start.lambda_g;
  if (start.lambda_x.size() == n) lx_ = start.lambda_x;
  f_ = 0.0;
  if (!ev_->objective(x_.data(), f_) || !ev_->gradient(x_.data(), grad_.data()) ||
      !ev_->constraints(x_.data(), g_.data()) || !ev_->jacobian(x_.data(), jv_.data()))
    return false;
  J_.setZero();
  for (int k = 0; k < jp_.nnz(); ++k) J_(jp_.rows[k], jp_.cols[k]) = jv_[k];
  return true;
}

QpWarmStart* SqpSolver::warm_active_set(const NlpStart& start) {
  if (!start.has_duals()) return nullptr;
  const NlpBounds& b = *bounds_;
  warm_.active_set.in.assign(m_, QpBound::kInactive);
  warm_.active_set.x.assign(n_, QpBound::kInactive);
  for (int i = 0; i < m_; ++i) {
    if (eq_[i]) warm_.active_set.in[i] = QpBound::kEquality;
    else if (lg_[i] > 0 && is_finite_bound(b.g_ub[i])) warm_.active_set.in[i] = QpBound::kUpper;
    else if (lg_[i] < 0 && is_finite_bound(b.g_lb[i])) warm_.active_set.in[i] = QpBound::kLower;
  }
  for (int j = 0; j < n_; ++j) {
    if (fixed_[j]) warm_.active_set.x[j] = QpBound::kEquality;
    else if (lx_[j] > 0 && is_finite_bound(b.x_ub[j])) warm_.active_set.x[j] = QpBound::kUpper;
    else if (lx_[j] < 0 && is_finite_bound(b.x_lb[j])) warm_.active_set.x[j] = QpBound::kLower;
  }
  return &warm_;
}

double SqpSolver::violation(const VectorXd& gv, double* vmax) const {
  const NlpBounds& b = *bounds_;
  double v1 = 0.0, vm = 0.0;
  for (int i = 0; i < m_; ++i) {
    double e = 0.0;
    if (is_finite_bound(b.g_lb[i])) e = std::max(e, b.g_lb[i] - gv[i]);
    if (is_finite_bound(b.g_ub[i])) e = std::max(e, gv[i] - b.g_ub[i]);
    v1 += e;
    vm = std::max(vm, e);
  }
  if (vmax) *vmax = vm;
  return v1;
}

SqpSolver::Measures SqpSolver::measure() {
  const NlpBounds& b = *bounds_;
  Measures ms;
  ms.viol1 = violation(g_, &ms.vmax);
  stat_ = grad_ + lx_;
  stat_.noalias() += J_.transpose() * lg_;
  ms.stat = n_ ? stat_.cwiseAbs().maxCoeff() : 0.0;
  for (int i = 0; i < m_; ++i) {
    if (eq_[i] || lg_[i] == 0.0) continue;
    const double bd = lg_[i] > 0 ? b.g_ub[i] : b.g_lb[i];
    ms.compl_ = std::max(ms.compl_, is_finite_bound(bd) ? std::abs(lg_[i] * (g_[i] - bd)) : std::abs(lg_[i]));
  }
  for (int j = 0; j < n_; ++j) {
    if (fixed_[j] || lx_[j] == 0.0) continue;
    const double bd = lx_[j] > 0 ? b.x_ub[j] : b.x_lb[j];
    ms.compl_ = std::max(ms.compl_, is_finite_bound(bd) ? std::abs(lx_[j] * (x_[j] - bd)) : std::abs(lx_[j]));
  }
  const int nm = std::max(1, n_ + m_);
  ms.s_d = std::max(100.0, (lg_.lpNorm<1>() + lx_.lpNorm<1>()) / nm) / 100.0;
  return ms;
}

void SqpSolver::fill(NlpResult& r, const Measures& ms) const {
  r.x = x_;
  r.g = g_;
  r.lambda_g = lg_;
  r.lambda_x = lx_;
  r.details["qp_iterations"] = qp_iterations_;
  r.details["backtracks"] = backtracks_;
  r.details["second_order_corrections"] = soc_accepted_;
  r.details["elastic_iterations"] = elastic_iterations_;
  r.details["max_regularization"] = max_reg_;
  r.details["max_violation"] = ms.vmax;
  r.details["dual_infeasibility"] = ms.stat;
  r.details["complementarity"] = ms.compl_;
  r.details["penalty"] = nu_;
}

bool SqpSolver::qp_hessian(double& scale, double& rho) {
  scale = 1.0;
  if (exact_) {
    if (!ev_->hessian(x_.data(), 1.0, lg_.data(), hv_.data())) return false;
    Hbase_.setZero();
    for (int q = 0; q < hp_.nnz(); ++q) {
      Hbase_(hp_.rows[q], hp_.cols[q]) += hv_[q];
      if (hp_.rows[q] != hp_.cols[q]) Hbase_(hp_.cols[q], hp_.rows[q]) += hv_[q];
    }
    scale = std::max(1.0, Hbase_.diagonal().cwiseAbs().maxCoeff());
    rho = o_.eq_regularization * scale;
    if (rho > 0) {
      for (int i = 0; i < m_; ++i) {
        const auto& e = eq_entries_[i];
        for (int a : e)
          for (int c : e) Hbase_(jp_.cols[a], jp_.cols[c]) += rho * jv_[a] * jv_[c];
      }
    }
    for (int j = 0; j < n_; ++j)
      if (fixed_[j]) Hbase_(j, j) += scale;
  } else {
    Hbase_ = B_;
    scale = std::max(1.0, B_.diagonal().cwiseAbs().maxCoeff());
    rho = 0.0;
  }
  return true;
}

void SqpSolver::qp_bounds() {
  const NlpBounds& b = *bounds_;
  qpp_.g = grad_;
  qpp_.C = J_;
  for (int i = 0; i < m_; ++i) {
    qpp_.l_in[i] = is_finite_bound(b.g_lb[i]) ? b.g_lb[i] - g_[i] : -kQpInfinity;
    qpp_.u_in[i] = is_finite_bound(b.g_ub[i]) ? b.g_ub[i] - g_[i] : kQpInfinity;
  }
  for (int j = 0; j < n_; ++j) {
    qpp_.lx[j] = is_finite_bound(b.x_lb[j]) ? b.x_lb[j] - x_[j] : -kQpInfinity;
    qpp_.ux[j] = is_finite_bound(b.x_ub[j]) ? b.x_ub[j] - x_[j] : kQpInfinity;
  }
}

SqpSolver::StepKind SqpSolver::qp_step(const Measures& ms, double scale, double& lin_viol, std::string& msg) {
  const int n = n_;
  const bool qp_ok = solve_qp(warm_ptr_, scale, o_.max_step * (1.0 + (n ? x_.cwiseAbs().maxCoeff() : 0.0)));
  qp_iterations_ += qr_.iterations;
  lin_viol = 0.0;
  if (qp_ok) {
    d_ = qr_.x;
    lg_new_ = qr_.lambda_in;
    lx_new_ = qr_.lambda_x;
    warm_.assign(qr_);
    warm_ptr_ = &warm_;
    return StepKind::kQp;
  }
  if (qr_.status != QpStatus::kInfeasible) {
    msg = std::string("QP subproblem: ") + to_string(qr_.status) + ": " + qr_.message;
    return StepKind::kQpFailed;
  }
  // Inconsistent linearization: elastic QP, penalty raised until the linearized violation
  // drops by 10 %.
  ++elastic_iterations_;
  nu_e_ = std::max({nu_e_, nu_, 10.0 * (1.0 + grad_.cwiseAbs().maxCoeff())});
  for (;;) {
    if (!solve_elastic(nu_e_, scale)) {
      msg = "elastic QP failed: " + qr_el_.message;
      return StepKind::kElasticFailed;
    }
    d_ = qr_el_.x.head(n);
    lin_viol = lin_violation(d_);
    if (ms.viol1 - lin_viol >= 0.1 * ms.viol1 || nu_e_ >= kElasticPenaltyMax) break;
    nu_e_ *= 10.0;
  }
  lg_new_ = qr_el_.lambda_in;
  lx_new_ = qr_el_.lambda_x.head(n);
  warm_ptr_ = nullptr;
  // No first-order reduction of the violation possible and no step of the penalty function
  // f + ν_e·viol either: a stationary point of the violation (not merely a point where the
  // row gradients vanish but the objective still moves x).
  const double xs = 1.0 + (n ? x_.cwiseAbs().maxCoeff() : 0.0);
  if (ms.viol1 - lin_viol <= 1e-9 * std::max(1.0, ms.viol1) && ms.vmax > o_.constr_viol_tol &&
      (n == 0 || d_.cwiseAbs().maxCoeff() <= 1e-9 * xs)) {
    msg = "converged to a stationary point of the constraint violation (max violation " + std::to_string(ms.vmax) + ")";
    return StepKind::kStationaryInfeasible;
  }
  return StepKind::kElastic;
}

int SqpSolver::line_search(bool elastic, double rho, double D, double phi0, double& alpha, double& ft) {
  const NlpBounds& b = *bounds_;
  const int n = n_, m = m_;
  alpha = 1.0;
  auto trial = [&](const VectorXd& step, double a) -> int {  // 1 accept, 0 reject, -1 eval error
    for (int j = 0; j < n; ++j) {
      double v = x_[j] + a * step[j];
      if (is_finite_bound(b.x_lb[j])) v = std::max(v, b.x_lb[j]);
      if (is_finite_bound(b.x_ub[j])) v = std::min(v, b.x_ub[j]);
      xt_[j] = v;
    }
    if (!ev_->objective(xt_.data(), ft) || !ev_->constraints(xt_.data(), gt_.data())) return -1;
    const double phit = ft + nu_ * violation(gt_, nullptr);
    return phit <= phi0 + kArmijo * a * std::min(D, 0.0) + 1e-14 * std::abs(phi0) ? 1 : 0;
  };
  int tr = trial(d_, 1.0);
  if (tr < 0) return -1;
  bool accepted = tr == 1;
  if (!accepted && !elastic && o_.second_order_correction && m > 0) {
    // Second-order correction: J d̂ + g(x + d) − J d within the row bounds.
    const VectorXd lin = gt_ - J_ * d_;
    QpProblem& P = qpp_;
    for (int i = 0; i < m; ++i) {
      P.l_in[i] = is_finite_bound(b.g_lb[i]) ? b.g_lb[i] - lin[i] : -kQpInfinity;
      P.u_in[i] = is_finite_bound(b.g_ub[i]) ? b.g_ub[i] - lin[i] : kQpInfinity;
    }
    qp_.solve_into(P, &warm_, qr_soc_);
    if (qr_soc_.ok()) {
      const int t2 = trial(qr_soc_.x, 1.0);
      if (t2 < 0) return -1;
      if (t2 == 1) {
        accepted = true;
        ++soc_accepted_;
        d_ = qr_soc_.x;
        lg_new_ = qr_soc_.lambda_in;
        lx_new_ = qr_soc_.lambda_x;
        if (rho > 0)
          for (int i = 0; i < m; ++i)
            if (eq_[i]) lg_new_[i] += rho * J_.row(i).dot(d_);
        warm_.assign(qr_soc_);
      }
    }
  }
  for (int ls = 0; !accepted && ls < o_.max_line_search; ++ls) {
    alpha *= 0.5;
    ++backtracks_;
    tr = trial(d_, alpha);
    if (tr < 0) return -1;
    accepted = tr == 1;
  }
  return accepted ? 1 : 0;
}

void SqpSolver::bfgs_update(int k) {
  yv_ = grad_;
  yv_.noalias() += J_.transpose() * lg_;
  yv_ -= gl_old_;
  const double ss = s_.squaredNorm();
  if (ss <= 1e-20) return;
  if (k == 0) {
    const double sy = s_.dot(yv_), yy = yv_.squaredNorm();
    if (sy > 0 && yy > 0) B_ *= yy / sy;
  }
  Bs_.noalias() = B_ * s_;
  const double sBs = s_.dot(Bs_), sy = s_.dot(yv_);
  if (sBs <= 0) return;
  if (sy < 0.2 * sBs) {
    const double th = 0.8 * sBs / (sBs - sy);
    yv_ = th * yv_ + (1 - th) * Bs_;
  }
  const double sr = s_.dot(yv_);
  if (sr > 0) {
    B_.noalias() -= (Bs_ * Bs_.transpose()) / sBs;
    B_.noalias() += (yv_ * yv_.transpose()) / sr;
  }
}

NlpResult SqpSolver::solve(const NlpProblem& problem, const NlpStart& start) {
  const auto t0 = Clock::now();
  const double time_limit = effective_time_limit(o_.time_limit, start);
  NlpResult r;
  r.details["solver"] = "sqp";
  const int n = problem.num_variables(), m = problem.num_constraints();
  if (start.x0.size() != n)
    throw InputError("sqp: start.x0 has " + std::to_string(start.x0.size()) + " entries, the problem '" +
                     problem.name() + "' has n = " + std::to_string(n));
  auto finish = [&](NlpStatus s, std::string msg) {
    r.status = s;
    r.message = std::move(msg);
    r.wall_time = std::chrono::duration<double>(Clock::now() - t0).count();
    if (o_.print_level >= 1)
      std::fprintf(stderr, "sqp: %s after %d iterations (%s), f = %.10g\n", to_string(s), r.iterations,
                   r.message.c_str(), r.f);
    return r;
  };
  r.x = start.x0;
  r.g = VectorXd::Zero(m);
  r.lambda_g = VectorXd::Zero(m);
  r.lambda_x = VectorXd::Zero(n);
  if (const auto issues = check_problem(problem); !issues.empty())
    return finish(NlpStatus::kInvalidProblem, "invalid problem '" + problem.name() + "': " + issues.front());

  resize(n, m);
  NlpBounds b(problem);
  bounds_ = &b;
  ev_.emplace(problem);
  jp_ = problem.jacobian_structure();
  exact_ = problem.has_hessian();
  hp_ = exact_ ? problem.hessian_structure() : SparsityPattern{};
  r.details["hessian"] = exact_ ? "exact" : "bfgs";
  auto eval_error = [&](const char* where) {
    r.x = x_;
    r.failed_evaluation = ev_->last_failure();
    std::string msg = "evaluation error";
    msg += where;
    msg += ": ";
    msg += ev_->last_failure_message();
    return finish(NlpStatus::kEvaluationError, msg);
  };
  if (!initialize(start)) return eval_error(" at the start");
  warm_ptr_ = warm_active_set(start);
  if (!exact_) B_.setIdentity();
  nu_ = nu_e_ = 0.0;
  qp_iterations_ = backtracks_ = soc_accepted_ = elastic_iterations_ = 0;
  bool last_elastic = false;

  for (int k = 0;; ++k) {
    r.iterations = k;
    const Measures ms = measure();
    if (o_.print_level >= 2)
      std::fprintf(stderr, "sqp %3d  f %.10e  inf_pr %.2e  inf_du %.2e  compl %.2e  nu %.2e\n", k, f_, ms.vmax,
                   ms.stat, ms.compl_, nu_);
    r.f = f_;
    bool go = true;
    try {
      go = problem.on_iteration({k, f_, ms.vmax, ms.stat});
    } catch (...) {
      go = false;
    }
    if (!go) {
      fill(r, ms);
      return finish(NlpStatus::kUserStop, "stopped by the problem's on_iteration");
    }
    if (ms.vmax <= o_.constr_viol_tol && ms.stat / ms.s_d <= o_.tol && ms.compl_ / ms.s_d <= o_.tol) {
      fill(r, ms);
      return finish(NlpStatus::kSolved, "optimal solution found");
    }
    if (k >= o_.max_iter) {
      fill(r, ms);
      if (last_elastic && ms.vmax > o_.constr_viol_tol)
        return finish(NlpStatus::kInfeasible, "no feasible point found within max_iter (elastic mode)");
      return finish(NlpStatus::kIterationLimit, "max_iter reached");
    }
    if (time_limit > 0 && std::chrono::duration<double>(Clock::now() - t0).count() > time_limit) {
      fill(r, ms);
      return finish(NlpStatus::kTimeLimit, "time_limit reached");
    }

    double scale = 1.0, rho = 0.0;
    if (!qp_hessian(scale, rho)) return eval_error("");
    qp_bounds();
    double lin_viol = 0.0;
    std::string why;
    const StepKind step = qp_step(ms, scale, lin_viol, why);
    if (step == StepKind::kQpFailed || step == StepKind::kElasticFailed) {
      fill(r, ms);
      return finish(NlpStatus::kFailed, why);
    }
    if (step == StepKind::kStationaryInfeasible) {
      fill(r, ms);
      return finish(NlpStatus::kInfeasible, why);
    }
    const bool elastic = step == StepKind::kElastic;
    last_elastic = elastic;
    // Penalty from the QP's raw multipliers (descent of the merit with the regularized B), then
    // the equality multipliers corrected for ρ J_eᵀ J_e.
    const double lmax = m ? lg_new_.cwiseAbs().maxCoeff() : 0.0;
    if (rho > 0)
      for (int i = 0; i < m; ++i)
        if (eq_[i]) lg_new_[i] += rho * J_.row(i).dot(d_);
    nu_ = std::max({nu_, 1.1 * lmax + 1e-8, 1.1 * (m ? lg_new_.cwiseAbs().maxCoeff() : 0.0) + 1e-8});
    if (elastic) nu_ = std::max(nu_, nu_e_);
    if (!elastic) lin_viol = lin_violation(d_);
    const double D = grad_.dot(d_) + nu_ * (lin_viol - ms.viol1);
    const double phi0 = f_ + nu_ * ms.viol1;

    double alpha = 1.0, ft = 0.0;
    const int ls = line_search(elastic, rho, D, phi0, alpha, ft);
    if (ls < 0) return eval_error(" in the line search");
    if (ls == 0) {
      fill(r, ms);
      return finish(NlpStatus::kFailed, "line search failed (no decrease of the l1 merit function)");
    }
    // Step.
    if (!exact_) {
      gl_old_ = grad_;
      gl_old_.noalias() += J_.transpose() * (lg_ + alpha * (lg_new_ - lg_));
    }
    s_ = xt_ - x_;
    x_ = xt_;
    g_ = gt_;
    f_ = ft;
    lg_ += alpha * (lg_new_ - lg_);
    lx_ += alpha * (lx_new_ - lx_);
    if (!ev_->gradient(x_.data(), grad_.data()) || !ev_->jacobian(x_.data(), jv_.data())) return eval_error("");
    J_.setZero();
    for (int q = 0; q < jp_.nnz(); ++q) J_(jp_.rows[q], jp_.cols[q]) = jv_[q];
    if (!exact_) bfgs_update(k);
  }
}

void register_sqp(romopt::plugin::Registrar& reg) {
  const SqpOptions d;
  reg.add<NlpSolver>(
      {.description = "dense line-search SQP for small NLPs (exact Hessian or damped BFGS, Goldfarb-Idnani QP "
                      "subproblems warm-started across iterations and solves, l1 merit + second-order "
                      "correction, elastic mode); not for large sparse problems",
       .options =
           {{"tol", OptionType::kNumber, d.tol, "scaled dual infeasibility and complementarity tolerance", above(0)},
            {"constr_viol_tol", OptionType::kNumber, d.constr_viol_tol, "absolute constraint violation tolerance",
             above(0)},
            {"max_iter", OptionType::kInt, d.max_iter, "most SQP iterations", at_least(0)},
            {"print_level", OptionType::kInt, d.print_level, "0 silent, 1 summary, 2 per iteration (stderr)", at_least(0)},
            {"time_limit", OptionType::kNumber, d.time_limit, "wall-clock limit in seconds (0: none)", at_least(0)},
            {"max_line_search", OptionType::kInt, d.max_line_search, "most step halvings per iteration", at_least(0)},
            {"second_order_correction", OptionType::kBool, d.second_order_correction,
             "try one second-order correction when the full step is rejected", {}},
            {"eq_regularization", OptionType::kNumber, d.eq_regularization,
             "rho / max(1, max |W_ii|) of the rho J_e^T J_e convexification (0: off)", at_least(0)},
            {"max_step", OptionType::kNumber, d.max_step,
             "QP steps longer than max_step * (1 + |x|_inf) get more Hessian regularization", above(0)},
            {"qp_max_iterations", OptionType::kInt, d.qp_max_iterations, "most active-set changes per QP",
             at_least(1)}},
       .open_options = false,
       .check_options = {},
       .create =
           [](const romopt::plugin::Options& o) {
             SqpOptions s;
             s.tol = o.get<double>("tol");
             s.constr_viol_tol = o.get<double>("constr_viol_tol");
             s.max_iter = o.get<int>("max_iter");
             s.print_level = o.get<int>("print_level");
             s.time_limit = o.get<double>("time_limit");
             s.max_line_search = o.get<int>("max_line_search");
             s.second_order_correction = o.get<bool>("second_order_correction");
             s.eq_regularization = o.get<double>("eq_regularization");
             s.qp_max_iterations = o.get<int>("qp_max_iterations");
             s.max_step = o.get<double>("max_step");
             return std::make_unique<SqpSolver>(s);
           }});
}

}  // namespace
}  // namespace romopt::plugins::sqp_solver

ROMOPT_PLUGIN("sqp", "nlp_solver", "1.0.0", romopt::plugins::sqp_solver::register_sqp)
