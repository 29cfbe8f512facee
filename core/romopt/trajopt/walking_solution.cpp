#include "romopt/trajopt/walking_solution.h"

#include <chrono>
#include <cmath>

#include "romopt/multibody/multibody.h"
#include "romopt/optim/problem_view.h"

namespace romopt::trajopt {

namespace mb = romopt::multibody;

namespace {
std::vector<double> vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }
}  // namespace

ViolationReport constraint_violation(const WalkingProblem& p, const Eigen::VectorXd& x) {
  ViolationReport r;
  const optim::NlpBounds b(p);
  Eigen::VectorXd g(p.num_constraints());
  if (!p.constraints(x, g)) {
    r.max = INFINITY;
    r.where = "evaluation failed";
    return r;
  }
  for (const auto& blk : p.blocks())
    for (int i = blk.row; i < blk.row + blk.rows; ++i) {
      const double v = std::max({b.g_lb(i) - g(i), g(i) - b.g_ub(i), 0.0});
      if (v > r.max) {
        r.max = v;
        r.where = blk.name;
      }
    }
  for (int i = 0; i < x.size(); ++i) {
    const double v = std::max({b.x_lb(i) - x(i), x(i) - b.x_ub(i), 0.0});
    if (v > r.max) {
      r.max = v;
      r.where = "bounds";
    }
  }
  return r;
}

DriftReport integration_drift(const WalkingProblem& p, const Eigen::VectorXd& x, int substeps) {
  const auto& model = p.robot().model();
  const auto& B = p.robot().B();
  const auto& L = p.layout();
  const ConfigurationMap cm(model);
  mb::Data<double> data(model);
  mb::ConstraintData<double> cdata(model, p.stance_set());
  const double h = p.time_step();
  DriftReport d;
  auto f = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& u,
               const Eigen::VectorXd& lam) -> Eigen::VectorXd {
    const Eigen::VectorXd qh = cm.normalized(q);
    mb::computeConstraints<double>(model, data, p.stance_set(), cdata, qh);
    const Eigen::VectorXd tau = B * u + cdata.J.transpose() * lam;
    return mb::forwardDynamics<double>(model, data, qh, v, tau);
  };
  for (int k = 0; k + 1 < p.knots(); ++k) {
    const auto& a = L.knots[k];
    const auto& b = L.knots[k + 1];
    const auto& iv = L.intervals[k];
    const Eigen::VectorXd ua = a.u.of(x), ub = b.u.of(x);
    const Eigen::VectorXd la = a.lambda.of(x), lc = iv.lambda.of(x), lb = b.lambda.of(x);
    auto u_at = [&](double s) -> Eigen::VectorXd { return (1 - s) * ua + s * ub; };
    auto l_at = [&](double s) -> Eigen::VectorXd {  // quadratic through s = 0, ½, 1
      return 2 * (s - 0.5) * (s - 1) * la - 4 * s * (s - 1) * lc + 2 * s * (s - 0.5) * lb;
    };
    Eigen::VectorXd q = a.q.of(x), v = a.v.of(x);
    const double dt = h / substeps;
    for (int i = 0; i < substeps; ++i) {
      const double s0 = static_cast<double>(i) / substeps, sm = s0 + 0.5 / substeps, s1 = s0 + 1.0 / substeps;
      // RK4 on (q, v) with q advanced by integrate() (the tangent increments averaged)
      const Eigen::VectorXd k1v = f(q, v, u_at(s0), l_at(s0));
      const Eigen::VectorXd k1q = v;
      const Eigen::VectorXd q2 = mb::integrate<double>(model, q, k1q, 0.5 * dt);
      const Eigen::VectorXd v2 = v + 0.5 * dt * k1v;
      const Eigen::VectorXd k2v = f(q2, v2, u_at(sm), l_at(sm));
      const Eigen::VectorXd k2q = v2;
      const Eigen::VectorXd q3 = mb::integrate<double>(model, q, k2q, 0.5 * dt);
      const Eigen::VectorXd v3 = v + 0.5 * dt * k2v;
      const Eigen::VectorXd k3v = f(q3, v3, u_at(sm), l_at(sm));
      const Eigen::VectorXd k3q = v3;
      const Eigen::VectorXd q4 = mb::integrate<double>(model, q, k3q, dt);
      const Eigen::VectorXd v4 = v + dt * k3v;
      const Eigen::VectorXd k4v = f(q4, v4, u_at(s1), l_at(s1));
      const Eigen::VectorXd k4q = v4;
      q = mb::integrate<double>(model, q, Eigen::VectorXd((k1q + 2 * k2q + 2 * k3q + k4q) / 6), dt);
      v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    d.q = std::max(d.q, mb::difference<double>(model, cm.normalized(b.q.of(x)), cm.normalized(q)).lpNorm<Eigen::Infinity>());
    d.v = std::max(d.v, (v - b.v.of(x)).lpNorm<Eigen::Infinity>());
  }
  return d;
}

namespace {

/// Stops a solve whose exact Hessian needed inertia correction at kCrawlIterations iterations in
/// a row: the sign of a crawl (see solve_walking). Only while the solver evaluates the exact
/// Hessian (a quasi-Newton solve is never stopped: there is nothing to retry it with). The
/// problem's own on_iteration is still called.
constexpr int kCrawlIterations = 50;
class CrawlGuard : public optim::ProblemView {
 public:
  explicit CrawlGuard(const WalkingProblem& p) : ProblemView(p), walking_(p), hessian_calls_(p.hessian_calls()) {}
  bool on_iteration(const optim::NlpIteration& it) const override {
    if (!p_.on_iteration(it)) return false;
    run_ = it.regularization > 0 ? run_ + 1 : 0;
    if (run_ >= kCrawlIterations && used_hessian()) stopped_ = true;
    return !stopped_;
  }
  bool stopped() const { return stopped_; }
  bool used_hessian() const { return walking_.hessian_calls() > hessian_calls_; }

 private:
  const WalkingProblem& walking_;
  const int hessian_calls_;
  mutable int run_ = 0;
  mutable bool stopped_ = false;
};

}  // namespace

WalkingSolution solve_walking(const WalkingProblem& p, optim::NlpSolver& solver, const optim::NlpStart& start) {
  WalkingSolution s;
  const auto t0 = std::chrono::steady_clock::now();
  const CrawlGuard guarded(p);
  s.result = solver.solve(guarded, start);
  // The exact Hessian can make the interior-point method crawl: negative curvature, an inertia
  // correction at every iteration, hundreds of short steps. Without it (the solver's quasi-Newton
  // model) the same start often converges, and fast (docs/trajopt.md, "First-order retry"). A
  // crawl is stopped after kCrawlIterations regularized iterations in a row, or ends at the
  // iteration limit.
  const bool crawled = guarded.stopped();
  if ((crawled || s.result.status == optim::NlpStatus::kIterationLimit) && guarded.used_hessian()) {
    s.first_order_retry = true;
    s.exact_hessian_iterations = s.result.iterations;
    s.retry_reason = crawled ? "regularized" : "iteration_limit";
    optim::NlpResult retry = solver.solve(optim::WithoutHessian(p), start);
    if (retry.ok()) s.result = std::move(retry);
    else if (crawled) s.result = solver.solve(p, start);  // the exact solve as it was, to its end
  }
  s.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.solved = s.result.ok();
  if (s.result.x.size() == p.num_variables()) {
    s.cost_parts = p.cost_parts(s.result.x);
    for (const auto& [n, v] : s.cost_parts) s.cost += v;
    s.violation = constraint_violation(p, s.result.x);
    s.drift = integration_drift(p, s.result.x);
  }
  return s;
}

nlohmann::json WalkingSolution::to_json(const WalkingProblem& p) const {
  nlohmann::json j;
  j["status"] = solved ? "solved" : (result.status == optim::NlpStatus::kInfeasible ? "infeasible" : "failed");
  j["solver_status"] = optim::to_string(result.status);
  j["message"] = result.message;
  j["cost"] = cost;
  nlohmann::json parts = nlohmann::json::object();
  for (const auto& [n, v] : cost_parts) parts[n] = v;
  j["cost_parts"] = parts;
  j["constraint_violation"] = {{"max", violation.max}, {"where", violation.where}};
  j["integration_drift"] = {{"q", drift.q}, {"v", drift.v}};
  j["solver"] = {{"iterations", result.iterations}, {"wall_time_s", solve_seconds}, {"details", result.details}};
  if (first_order_retry)
    j["solver"]["first_order_retry"] = {
        {"exact_hessian_iterations", exact_hessian_iterations}, {"reason", retry_reason}, {"solved", solved}};
  if (result.x.size() != p.num_variables()) return j;
  const Eigen::VectorXd& x = result.x;
  const auto& L = p.layout();
  nlohmann::json t = nlohmann::json::array(), q = t, v = t, vd = t, u = t, lam = t, y = t, yd = t, tau = t;
  SignalMotion sm;
  const ConfigurationMap cm(p.robot().model());
  for (int k = 0; k < p.knots(); ++k) {
    const auto& kn = L.knots[k];
    t.push_back(k * p.time_step());
    q.push_back(vec(kn.q.of(x)));
    v.push_back(vec(kn.v.of(x)));
    vd.push_back(vec(kn.vd.of(x)));
    u.push_back(vec(kn.u.of(x)));
    lam.push_back(vec(kn.lambda.of(x)));
    tau.push_back(vec(kn.tau.of(x)));
    if (p.rom()) {
      p.signals()->motion(cm.normalized(kn.q.of(x)), kn.v.of(x), kn.vd.of(x), sm);
      const rom::RomEmbeddingMotion em = p.rom()->embed_motion(sm.s, sm.sd, sm.sdd);
      y.push_back(vec(em.y));
      yd.push_back(vec(em.ydot));
    }
  }
  j["trajectory"] = {{"t", t}, {"q", q}, {"v", v}, {"vdot", vd}, {"u", u}, {"lambda", lam},
                     {"y", y}, {"ydot", yd}, {"tau", tau},
                     {"v_plus", vec(L.vplus.of(x))}, {"impulse", vec(L.impulse.of(x))}};
  return j;
}

}  // namespace romopt::trajopt
