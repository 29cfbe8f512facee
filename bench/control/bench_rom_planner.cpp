// ROM planner solve times over a closed-loop ROM-only run: the LIP itself walks (exact
// integration between ticks) under the planner, re-planning every tick; cold (no warm start) vs
// warm (primal + dual from the previous plan), exact Hessian vs Ipopt's L-BFGS, for the LIP in
// the Table I bases of lip_rom() on Cassie (dynamics monomials of order 2 and 4).
// Needs the plugins cassie, ipopt, monomial, lip_dynamics, composite.
// `bench_rom_planner [--tick S] [--duration S] [--vx V] [--turn W] [--solver ipopt|sqp|nlopt]
//  [--ipopt JSON (extra solver options, also for sqp)] [--warm-exact-only 1]`
// With --solver sqp: the dense SQP plugin (tol 1e-2, constr_viol_tol 1e-4; without a Hessian it
// uses damped BFGS, the row "bfgs").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <time.h>

#include "romopt/control/lip_walk.h"
#include "romopt/control/rom_planner.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"

using namespace romopt;
using namespace romopt::control;

namespace {

double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/// min (x − 1)²: the solver plugin's fixed cost per solve.
class Trivial final : public optim::NlpProblem {
 public:
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 0; }
  void bounds(optim::VectorRef xl, optim::VectorRef xu, optim::VectorRef, optim::VectorRef) const override {
    xl[0] = -10;
    xu[0] = 10;
  }
  bool objective(const optim::ConstVectorRef& x, double& f) const override {
    f = (x[0] - 1) * (x[0] - 1);
    return true;
  }
  bool gradient(const optim::ConstVectorRef& x, optim::VectorRef g) const override {
    g[0] = 2 * (x[0] - 1);
    return true;
  }
  bool constraints(const optim::ConstVectorRef&, optim::VectorRef) const override { return true; }
  optim::SparsityPattern jacobian_structure() const override { return {}; }
  bool jacobian(const optim::ConstVectorRef&, optim::VectorRef) const override { return true; }
  bool has_hessian() const override { return true; }
  optim::SparsityPattern hessian_structure() const override {
    optim::SparsityPattern p;
    p.add(0, 0);
    return p;
  }
  bool hessian(const optim::ConstVectorRef&, double sigma, const optim::ConstVectorRef&, optim::VectorRef v) const override {
    v[0] = 2 * sigma;
    return true;
  }
};

struct Stats {
  std::vector<double> cpu;  // CPU seconds of the thread per plan() call
  std::vector<double> t;  // seconds per plan() call
  std::vector<int> iters;
  int failures = 0;
  double speed = 0.0;
};

double pct(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * v.size())) - 1);
  return v[i];
}

Stats run(const rom::Rom& rom, RomPlannerOptions opt, double tick, double duration, double vx, double turn) {
  RomPlanner planner(rom, opt);
  const double T = opt.stride_duration;
  PlannerCommand cmd;
  cmd.vx = vx;
  cmd.turning_rate = turn;
  LipWalkStart start;
  start.com = Eigen::Vector3d(0.0, 0.05, 0.9);
  Stats s;
  std::vector<Eigen::Vector3d> com;
  for (const auto& step : walk_lip(planner, cmd, duration, tick, start)) {
    if (step.t > 2 * T) {  // skip the start-up from standing
      s.t.push_back(step.result.total_seconds);
      s.cpu.push_back(step.cpu_seconds);
      s.iters.push_back(step.result.iterations);
    }
    if (!step.result.ok()) ++s.failures;
    com.push_back(step.com);
  }
  const int cycle = static_cast<int>(std::lround(2 * T / tick));
  if (static_cast<int>(com.size()) > cycle) s.speed = (com.back() - com[com.size() - 1 - cycle]).head<2>().norm() / (2 * T);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  double tick = 0.01, duration = 6.0, vx = 0.5, turn = 0.0;
  std::string solver = "ipopt";
  nlohmann::json extra = nlohmann::json::object();  // merged into the solver options
  bool only_warm_exact = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--tick")) tick = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--duration")) duration = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--vx")) vx = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--turn")) turn = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--solver")) solver = argv[i + 1];
    else if (!std::strcmp(argv[i], "--ipopt")) extra = nlohmann::json::parse(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--warm-exact-only")) only_warm_exact = std::atoi(argv[i + 1]) != 0;
  }
  auto& reg = plugin::Registry::global();
  auto robot = reg.create<robot::Robot>("cassie");
  std::printf("ROM planner, closed-loop ROM-only run: tick %.3f s, %.1f s, vx %.2f m/s, turn %.2f rad/s "
              "(times: whole plan() call, after the first two strides)\n", tick, duration, vx, turn);
  {
    const std::string fs = solver == "sqp" ? "sqp" : "ipopt";
    nlohmann::json so = {{"tol", 1e-2}, {"print_level", 0}};
    so.update(extra);
    auto solver = reg.create<optim::NlpSolver>(fs, so);
    Trivial tr;
    for (bool warm : {false, true}) {
      std::vector<double> w, c;
      int iters = 0;
      const optim::NlpResult first = solver->solve(tr, optim::NlpStart(Eigen::VectorXd::Constant(1, 0.0)));
      for (int i = 0; i < 200; ++i) {
        const optim::NlpStart st = warm ? optim::NlpStart::from(first) : optim::NlpStart(Eigen::VectorXd::Constant(1, 0.0));
        const double c0 = cpu_now();
        const optim::NlpResult r = solver->solve(tr, st);
        c.push_back(cpu_now() - c0);
        w.push_back(r.wall_time);
        iters = r.iterations;
      }
      std::printf("%s plugin floor: 1-variable problem, %s (%d iterations), 200 solves: wall median %.3f ms p99 %.3f ms, "
                  "CPU median %.3f ms\n", fs.c_str(), warm ? "warm from its solution" : "cold", iters, 1e3 * pct(w, 0.5),
                  1e3 * pct(w, 0.99), 1e3 * pct(c, 0.5));
    }
  }
  std::printf("%-12s %-5s %-7s %5s %9s %9s %9s %9s %9s %5s %4s %6s\n", "rom", "start", "hessian", "plans", "wall med",
              "wall p99", "wall max", "cpu med", "cpu p99", "iters", "fail", "speed");
  if (duration <= 0) return 0;  // the fixed-cost line only
  // The planner NLP's own evaluation costs at a solution (what Ipopt calls per iteration).
  for (int order : {2, 4}) {
    trajopt::LipRomConfig cfg;
    cfg.dynamics_order = order;
    const rom::Rom rom = trajopt::lip_rom(*robot, cfg);
    RomPlannerOptions exact_opt;
    exact_opt.fd_hessian = false;
    RomPlanner planner(rom, exact_opt);
    PlannerInput in;
    in.z0 << 0.0, -0.05, 0.9, 0.5, 0.1, 0.0;
    in.time_in_stride = 0.1;
    in.command.vx = vx;
    if (!planner.plan(in).ok()) continue;
    const RomPlannerProblem& pr = planner.problem();
    Eigen::VectorXd x = planner.plan().x, c(pr.num_constraints()), jv(pr.jacobian_structure().nnz()),
                    hv(pr.hessian_structure().nnz()), lam = planner.plan().lambda_g, gr(pr.num_variables());
    const int reps = 2000;
    double tc = 0, tj = 0, th = 0, tf = 0, thf = 0;
    RomPlannerProblem fd(std::make_shared<rom::Rom>(rom), pr.n_strides(), pr.knots_per_stride());
    fd.set_parameters(pr.parameters());
    fd.set_fd_hessian(true);
    for (int k = 0; k < reps; ++k) {
      x[7] += 1e-9;  // defeat the evaluation cache
      double c0 = cpu_now();
      pr.constraints(x, c);
      double c1 = cpu_now();
      pr.jacobian(x, jv);
      double c2 = cpu_now();
      pr.hessian(x, 1.0, lam, hv);
      double c3 = cpu_now();
      double f;
      pr.objective(x, f);
      pr.gradient(x, gr);
      double c4 = cpu_now();
      fd.hessian(x, 1.0, lam, hv);
      thf += cpu_now() - c4;
      tc += c1 - c0;
      tj += c2 - c1;
      th += c3 - c2;
      tf += c4 - c3;
    }
    std::printf("NLP evaluations, lip o%d (%d dynamics features), n %d, m %d, jac nnz %d, hess nnz %d: CPU us per call: "
                "constraints (with g, G at %d points) %.1f, jacobian %.1f, hessian %.1f (FD of the Jacobian %.1f), "
                "objective+gradient %.1f\n",
                order, rom.n_phi_d(), pr.num_variables(), pr.num_constraints(), static_cast<int>(jv.size()),
                static_cast<int>(hv.size()), pr.n_strides() * (2 * pr.knots_per_stride() - 1), 1e6 * tc / reps,
                1e6 * tj / reps, 1e6 * th / reps, 1e6 * thf / reps, 1e6 * tf / reps);
  }
  for (int order : {2, 4}) {
    trajopt::LipRomConfig cfg;
    cfg.embedding_order = 2;
    cfg.dynamics_order = order;
    const rom::Rom rom = trajopt::lip_rom(*robot, cfg);
    for (int hm : {0, 1, 2})  // exact Hessian, FD of the exact Jacobian, L-BFGS
      for (bool warm : {false, true}) {
        const bool exact = hm < 2;
        RomPlannerOptions opt;
        opt.fd_hessian = hm == 1;
        if (only_warm_exact && !(warm && exact)) continue;
        if (solver == "nlopt" && hm > 0) continue;
        if (solver == "sqp") {
          opt.solver = "sqp";
          opt.solver_options = {{"tol", 1e-2}, {"constr_viol_tol", 1e-4}, {"print_level", 0}, {"max_iter", 100}};
        }
        opt.solver_options.update(extra);
        if (solver == "nlopt") {
          opt.solver = solver;
          opt.solver_options = {{"xtol_rel", 1e-6}, {"ftol_rel", 1e-8}, {"kkt_tol", 1e-4}, {"feasibility_tol", 1e-4}};
        }
        opt.exact_hessian = exact;
        opt.warm_start = warm;
        const Stats s = run(rom, opt, tick, duration, vx, turn);
        std::vector<double> it(s.iters.begin(), s.iters.end());
        char name[32];
        std::snprintf(name, sizeof name, "lip o%d (%d)", order, rom.n_phi_d());
        std::printf("%-12s %-5s %-7s %5zu %9.3f %9.3f %9.3f %9.3f %9.3f %5.1f %4d %6.3f\n", name, warm ? "warm" : "cold",
                    hm == 0 ? "exact" : hm == 1 ? "fd-jac" : solver == "sqp" ? "bfgs" : "lbfgs", s.t.size(), 1e3 * pct(s.t, 0.5), 1e3 * pct(s.t, 0.99),
                    1e3 * pct(s.t, 1.0), 1e3 * pct(s.cpu, 0.5), 1e3 * pct(s.cpu, 0.99), pct(it, 0.5), s.failures, s.speed);
        std::fflush(stdout);
      }
  }
  return 0;
}
