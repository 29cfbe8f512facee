#include "romopt/modelopt/gradient_check.h"

#include <chrono>
#include <cmath>
#include <random>

#include "romopt/common/error.h"
#include "romopt/io/json_values.h"
#include "romopt/modelopt/envelope_gradient.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_solution.h"

namespace romopt::modelopt {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr auto num = io::number_or_null;
nlohmann::json vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

rom::Rom with_theta(const rom::Rom& rom, const Eigen::VectorXd& theta) {
  rom::Rom r = rom;
  r.set_theta(theta);
  return r;
}

}  // namespace

std::unique_ptr<trajopt::WalkingProblem> WalkingCase::problem(const rom::Rom& rom) const {
  return std::make_unique<trajopt::WalkingProblem>(robot, task, options, std::make_shared<const rom::Rom>(rom));
}

double relative_difference(double a, double ref) {
  if (ref == 0) return a == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return std::abs(a - ref) / std::abs(ref);
}

CostDifference resolved_cost_difference(const WalkingCase& c, const rom::Rom& rom, optim::NlpSolver& solver,
                                        const optim::NlpStart& warm, const Eigen::VectorXd& d, double epsilon) {
  CostDifference out;
  const Eigen::VectorXd theta = rom.theta();
  const auto t0 = Clock::now();
  out.ok = true;
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? epsilon : -epsilon;
    auto p = c.problem(with_theta(rom, theta + s * d));
    const trajopt::WalkingSolution sol = trajopt::solve_walking(*p, solver, warm);
    if (!sol.solved) {
      out.ok = false;
      if (!out.message.empty()) out.message += "; ";
      out.message += side == 0 ? "the solve at θ+εd did not converge (" : "the solve at θ−εd did not converge (";
      out.message += optim::to_string(sol.result.status);
      out.message += ": " + sol.result.message + ")";
    }
    (side == 0 ? out.cost_plus : out.cost_minus) = sol.cost;
    (side == 0 ? out.x_plus : out.x_minus) = sol.result.x;
    (side == 0 ? out.status_plus : out.status_minus) = optim::to_string(sol.result.status);
  }
  out.seconds = seconds_since(t0);
  if (out.ok) out.derivative = (out.cost_plus - out.cost_minus) / (2 * epsilon);
  return out;
}

ThetaDerivatives walking_theta_derivatives(const WalkingCase& c, const rom::Rom& rom, const trajopt::WalkingProblem& p,
                                           const Eigen::VectorXd& x, const Eigen::VectorXd& lambda_g,
                                           const Eigen::VectorXd& d, double theta_step) {
  const int n = p.num_variables(), m = p.num_constraints();
  ThetaDerivatives out;
  out.dg = Eigen::VectorXd::Zero(m);
  for (const auto& t : p.rom_parameter_jacobian(x)) out.dg[t.row()] += t.value() * d[t.col()];
  const Eigen::VectorXd theta = rom.theta();
  Eigen::VectorXd gl[2], jv, grad(n);
  double f[2];
  for (int side = 0; side < 2; ++side) {
    auto q = c.problem(with_theta(rom, theta + (side == 0 ? theta_step : -theta_step) * d));
    // The Jacobian pattern depends on θ (entries that vanish for zero Θ entries are left out),
    // so each perturbed problem is read in its own pattern.
    const optim::SparsityPattern jp = q->jacobian_structure();
    jv.resize(jp.nnz());
    if (!q->gradient(x, grad) || !q->jacobian(x, jv) || !q->objective(x, f[side]))
      throw StudyError("IFT: the walking problem at θ ± δd cannot be evaluated at the solution");
    gl[side] = grad;
    for (int k = 0; k < jp.nnz(); ++k) gl[side][jp.cols[k]] += jv[k] * lambda_g[jp.rows[k]];
  }
  out.dgradL = (gl[0] - gl[1]) / (2 * theta_step);
  out.df = (f[0] - f[1]) / (2 * theta_step);
  return out;
}

bool GradientCheck::ok() const {
  if (!solved || (options.ift && !ift_ok)) return false;
  for (const auto& d : directions)
    if (!d.fd_ok) return false;
  return true;
}

nlohmann::json GradientCheck::to_json() const {
  nlohmann::json dirs = nlohmann::json::array();
  for (const auto& d : directions)
    dirs.push_back({{"d", vec(d.d)},
                    {"envelope", num(d.envelope)},
                    {"fd", d.fd_ok ? num(d.fd) : nlohmann::json(nullptr)},
                    {"ift", num(d.ift)},
                    {"envelope_vs_fd", d.fd_ok ? num(relative_difference(d.envelope, d.fd)) : nlohmann::json(nullptr)},
                    {"ift_vs_fd", d.fd_ok ? num(relative_difference(d.ift, d.fd)) : nlohmann::json(nullptr)},
                    {"fd_ok", d.fd_ok},
                    {"fd_message", d.fd_message},
                    {"fd_status", d.fd_status},
                    {"cost_plus", num(d.cost_plus)},
                    {"cost_minus", num(d.cost_minus)},
                    {"fd_seconds", d.fd_seconds},
                    {"ift_seconds", d.ift_seconds},
                    {"ift_residual", num(d.ift_residual)},
                    {"dx_norm", num(d.dx_norm)},
                    {"dx_fd_norm", num(d.dx_fd_norm)},
                    {"dx_vs_fd", num(d.dx_relative_difference)},
                    {"ift_step_limit", num(d.ift_step_limit)}});
  return {{"schema", "romopt.check_gradient/1"},
          {"ok", ok()},
          {"solved", solved},
          {"message", message},
          {"cost", num(cost)},
          {"iterations", iterations},
          {"solve_seconds", solve_seconds},
          {"n_theta", theta.size()},
          {"theta", vec(theta)},
          {"gradient", vec(gradient)},
          {"gradient_norm", gradient.size() ? gradient.norm() : 0.0},
          {"envelope_seconds", envelope_seconds},
          {"options",
           {{"directions", options.directions},
            {"epsilon", options.epsilon},
            {"seed", options.seed},
            {"fd", options.fd},
            {"theta_step", options.theta_step},
            {"active_tol", options.ift_options.active_tol},
            {"hessian_step", options.ift_options.hessian_step}}},
          {"ift",
           {{"ok", ift_ok},
            {"message", ift_message},
            {"hessian", ift.hessian},
            {"hessian_colors", ift.hessian_colors},
            {"hessian_nnz", ift.hessian_nnz},
            {"hessian_seconds", ift.hessian_seconds},
            {"factor_seconds", ift.factor_seconds},
            {"free_variables", ift.free_variables},
            {"active_rows", ift.active_rows},
            {"active_inequalities", ift.active_inequalities},
            {"active_bounds", ift.active_bounds},
            {"weakly_active", ift.weakly_active},
            {"kkt_size", ift.kkt_size},
            {"kkt_nnz", ift.kkt_nnz},
            {"kkt_rank", ift.kkt_rank}}},
          {"directions", dirs}};
}

GradientCheck check_gradient(const WalkingCase& c, const rom::Rom& rom, optim::NlpSolver& solver,
                             const GradientCheckOptions& opt, const optim::NlpStart* start) {
  if (rom.n_theta() == 0) throw InputError("rom", "has no trainable parameters: nothing to check");
  GradientCheck out;
  out.options = opt;
  out.theta = rom.theta();
  auto p = c.problem(rom);
  const trajopt::WalkingSolution sol =
      trajopt::solve_walking(*p, solver, start ? *start : optim::NlpStart(trajopt::nominal_gait(*p)));
  out.solved = sol.solved;
  out.cost = sol.cost;
  out.iterations = sol.result.iterations;
  out.solve_seconds = sol.solve_seconds;
  if (!sol.solved) {
    out.message = "the solve at θ did not converge (";
    out.message += optim::to_string(sol.result.status);
    out.message += ": " + sol.result.message + ")";
    return out;
  }
  auto t0 = Clock::now();
  out.gradient = envelope_gradient(*p, sol);
  out.envelope_seconds = seconds_since(t0);

  std::unique_ptr<IftSensitivity> ift;
  if (opt.ift) {
    ift = std::make_unique<IftSensitivity>(*p, sol.result.x, sol.result.lambda_g, sol.result.lambda_x, opt.ift_options);
    out.ift_ok = ift->ok();
    out.ift_message = ift->message();
    out.ift = ift->info();
  }
  Eigen::VectorXd grad_f(p->num_variables());
  p->gradient(sol.result.x, grad_f);
  const optim::NlpBounds bounds(*p);
  const optim::SparsityPattern jp = p->jacobian_structure();
  Eigen::VectorXd jv(jp.nnz()), g(p->num_constraints());
  p->jacobian(sol.result.x, jv);
  p->constraints(sol.result.x, g);
  // the largest |t| keeping inactive rows and bounds feasible along the linear path
  auto step_limit = [&](const Eigen::VectorXd& dx, const Eigen::VectorXd& dg) {
    Eigen::VectorXd rate = dg;
    for (int k = 0; k < jp.nnz(); ++k) rate[jp.rows[k]] += jv[k] * dx[jp.cols[k]];
    double t = std::numeric_limits<double>::infinity();
    auto limit = [&](double v, double lb, double ub, double r, bool active) {
      if (active || r == 0.0) return;
      // both signs of t: the nearer bound in either direction
      for (double s : {1.0, -1.0}) {
        const double rs = s * r;
        const double room = rs > 0 ? ub - v : v - lb;
        if (optim::is_finite_bound(rs > 0 ? ub : lb)) t = std::min(t, std::max(0.0, room) / std::abs(r));
      }
    };
    for (int i = 0; i < g.size(); ++i) limit(g[i], bounds.g_lb[i], bounds.g_ub[i], rate[i], ift->row_active(i));
    for (int j = 0; j < dx.size(); ++j)
      limit(sol.result.x[j], bounds.x_lb[j], bounds.x_ub[j], dx[j], ift->bound_active(j));
    return t;
  };

  const optim::NlpStart warm = optim::NlpStart::from(sol.result);
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> normal;
  for (int k = 0; k < opt.directions; ++k) {
    DirectionCheck dc;
    dc.d.resize(rom.n_theta());
    for (int i = 0; i < dc.d.size(); ++i) dc.d[i] = normal(rng);
    dc.d.normalize();
    dc.envelope = out.gradient.dot(dc.d);
    CostDifference fd;
    if (opt.fd) fd = resolved_cost_difference(c, rom, solver, warm, dc.d, opt.epsilon);
    else fd.ok = true;  // not asked for
    dc.fd_ok = fd.ok;
    dc.fd_message = fd.message;
    dc.fd_status = fd.status_plus + "/" + fd.status_minus;
    dc.fd = fd.derivative;
    dc.fd_seconds = fd.seconds;
    dc.cost_plus = fd.cost_plus;
    dc.cost_minus = fd.cost_minus;
    if (ift && ift->ok()) {
      t0 = Clock::now();
      const ThetaDerivatives td =
          walking_theta_derivatives(c, rom, *p, sol.result.x, sol.result.lambda_g, dc.d, opt.theta_step);
      const Eigen::VectorXd dx = ift->solve(td.dgradL, td.dg, &dc.ift_residual);
      dc.ift_seconds = seconds_since(t0);
      if (dx.size()) {
        dc.ift = grad_f.dot(dx) + td.df;
        dc.dx_norm = dx.norm();
        dc.ift_step_limit = step_limit(dx, td.dg);
        if (fd.ok && opt.fd) {
          const Eigen::VectorXd dx_fd = (fd.x_plus - fd.x_minus) / (2 * opt.epsilon);
          dc.dx_fd_norm = dx_fd.norm();
          dc.dx_relative_difference = (dx - dx_fd).norm() / dx_fd.norm();
        }
      } else {
        out.ift_ok = false;
        out.ift_message = "IFT: the KKT solve failed";
      }
    }
    out.directions.push_back(std::move(dc));
  }
  return out;
}

}  // namespace romopt::modelopt
