#include "ipopt_qp_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ipopt_nlp_solver.h"
#include "romopt/optim/nlp_problem.h"

namespace romopt::plugins::ipopt {

using namespace romopt::optim;

namespace {

/// QpProblem as an NlpProblem: rows are [A_eq; C], dense Jacobian, lower-triangle Hessian.
class QpAsNlp : public NlpProblem {
 public:
  explicit QpAsNlp(const QpProblem& q) : q_(q), n_(q.num_variables()), me_(q.num_equalities()),
                                         mi_(q.num_inequalities()) {}
  int num_variables() const override { return n_; }
  int num_constraints() const override { return me_ + mi_; }
  void bounds(VectorRef x_lb, VectorRef x_ub, VectorRef g_lb, VectorRef g_ub) const override {
    if (q_.lx.size() == n_) x_lb = q_.lx; else x_lb.setConstant(-kNlpInfinity);
    if (q_.ux.size() == n_) x_ub = q_.ux; else x_ub.setConstant(kNlpInfinity);
    g_lb.head(me_) = q_.b_eq;
    g_ub.head(me_) = q_.b_eq;
    g_lb.tail(mi_) = q_.l_in;
    g_ub.tail(mi_) = q_.u_in;
  }
  bool objective(const ConstVectorRef& x, double& f) const override {
    f = 0.5 * x.dot(q_.H.selfadjointView<Eigen::Lower>() * x) + q_.g.dot(x);
    return true;
  }
  bool gradient(const ConstVectorRef& x, VectorRef gr) const override {
    gr = q_.H.selfadjointView<Eigen::Lower>() * x + q_.g;
    return true;
  }
  bool constraints(const ConstVectorRef& x, VectorRef g) const override {
    g.head(me_) = q_.A_eq * x;
    g.tail(mi_) = q_.C * x;
    return true;
  }
  SparsityPattern jacobian_structure() const override {
    SparsityPattern s;
    for (int i = 0; i < me_ + mi_; ++i)
      for (int j = 0; j < n_; ++j) s.add(i, j);
    return s;
  }
  bool jacobian(const ConstVectorRef&, VectorRef v) const override {
    int k = 0;
    for (int i = 0; i < me_; ++i)
      for (int j = 0; j < n_; ++j) v[k++] = q_.A_eq(i, j);
    for (int i = 0; i < mi_; ++i)
      for (int j = 0; j < n_; ++j) v[k++] = q_.C(i, j);
    return true;
  }
  bool has_hessian() const override { return true; }
  SparsityPattern hessian_structure() const override {
    SparsityPattern s;
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j <= i; ++j) s.add(i, j);
    return s;
  }
  bool hessian(const ConstVectorRef&, double sigma, const ConstVectorRef&,
               VectorRef v) const override {
    int k = 0;
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j <= i; ++j) v[k++] = sigma * q_.H(i, j);
    return true;
  }
  std::string name() const override { return "qp"; }

 private:
  const QpProblem& q_;
  int n_, me_, mi_;
};

QpBound side(double v, double lo, double hi, double lambda) {
  if (lo == hi) return QpBound::kEquality;
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b)); };
  if (lambda >= 0 && is_finite_bound(hi) && near(v, hi)) return QpBound::kUpper;
  if (lambda <= 0 && is_finite_bound(lo) && near(v, lo)) return QpBound::kLower;
  return QpBound::kInactive;
}

}  // namespace

IpoptQpSolver::IpoptQpSolver(nlohmann::json options) : options_(std::move(options)) {
  // Tight defaults (the QP cross-check compares to 1e-8) and no bound relaxation.
  for (auto [k, v] : {std::pair<const char*, double>{"tol", 1e-12}, {"constr_viol_tol", 1e-12},
                      {"dual_inf_tol", 1e-12}, {"compl_inf_tol", 1e-12},
                      {"bound_relax_factor", 0.0}})
    if (!options_.contains(k)) options_[k] = v;
  for (auto k : {"hessian_constant", "jac_c_constant", "jac_d_constant"})
    if (!options_.contains(k)) options_[k] = "yes";
}

QpSolverTraits IpoptQpSolver::traits() const {
  QpSolverTraits t;
  t.warm_start_reduces_iterations = false;
  t.requires_positive_definite = false;
  t.allocation_free = false;
  return t;
}

void IpoptQpSolver::solve_into(const QpProblem& q, const QpWarmStart* warm, QpResult& out) {
  const auto t0 = std::chrono::steady_clock::now();
  out = QpResult{};
  const std::string bad = q.check();
  if (!bad.empty()) {
    out.status = QpStatus::kInvalidProblem;
    out.message = bad;
    return;
  }
  const int n = q.num_variables(), me = q.num_equalities(), mi = q.num_inequalities();
  QpAsNlp nlp(q);
  NlpStart start(Eigen::VectorXd::Zero(n));
  if (warm && warm->x.size() == n) start.x0 = warm->x;
  IpoptNlpSolver solver(options_);
  const NlpResult r = solver.solve(nlp, start);
  out.x = r.x;
  out.objective = r.f;
  out.lambda_eq = r.lambda_g.size() == me + mi ? Eigen::VectorXd(r.lambda_g.head(me)) : Eigen::VectorXd::Zero(me);
  out.lambda_in = r.lambda_g.size() == me + mi ? Eigen::VectorXd(r.lambda_g.tail(mi)) : Eigen::VectorXd::Zero(mi);
  out.lambda_x = q.has_bounds() && r.lambda_x.size() == n ? r.lambda_x : Eigen::VectorXd::Zero(q.has_bounds() ? n : 0);
  if (!q.has_bounds()) out.lambda_x = Eigen::VectorXd::Zero(n);
  out.iterations = r.iterations;
  switch (r.status) {
    case NlpStatus::kSolved:
    case NlpStatus::kAcceptable: out.status = QpStatus::kSolved; break;
    case NlpStatus::kInfeasible: out.status = QpStatus::kInfeasible; break;
    case NlpStatus::kIterationLimit: out.status = QpStatus::kIterationLimit; break;
    case NlpStatus::kInvalidProblem: out.status = QpStatus::kInvalidProblem; break;
    default: out.status = QpStatus::kIterationLimit; break;
  }
  if (out.status != QpStatus::kSolved) out.message = "ipopt: " + r.message;
  if (out.status == QpStatus::kSolved && r.g.size() == me + mi) {
    out.active_set.in.resize(mi);
    for (int i = 0; i < mi; ++i)
      out.active_set.in[i] = side(r.g[me + i], q.l_in[i], q.u_in[i], out.lambda_in[i]);
    if (q.has_bounds()) {
      out.active_set.x.resize(n);
      for (int j = 0; j < n; ++j) {
        const double lo = q.lx.size() ? q.lx[j] : -kNlpInfinity;
        const double hi = q.ux.size() ? q.ux[j] : kNlpInfinity;
        out.active_set.x[j] = side(r.x[j], lo, hi, out.lambda_x[j]);
      }
    }
  }
  out.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace romopt::plugins::ipopt
