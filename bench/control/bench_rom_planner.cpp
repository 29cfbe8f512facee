// ROM planner solve times over a closed-loop ROM-only run: the LIP itself walks (exact
// integration between ticks) under the planner, re-planning every tick; cold (no warm start) vs
// warm (primal + dual from the previous plan), exact Hessian vs Ipopt's L-BFGS, for the LIP in
// the Table I bases of lip_rom() on Cassie (dynamics monomials of order 2 and 4).
// Needs the plugins cassie, ipopt, monomial, lip_dynamics, composite.
// `bench_rom_planner [--tick S] [--duration S] [--vx V] [--turn W] [--solver ipopt|nlopt]`
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <time.h>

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
  const double T = opt.stride_duration, g = 9.80665;
  WalkingFsm fsm(T, Side::kLeft, 0.0);
  Eigen::Vector3d foot(0.0, 0.1, 0.0), p(0.0, 0.05, 0.9), v = Eigen::Vector3d::Zero();
  double psi = 0.0, t = 0.0;
  int stride = 0;
  Stats s;
  std::vector<Eigen::Vector3d> com;
  while (t < duration - 1e-9) {
    const WalkingFsmState st = fsm.state(t);
    if (st.stride != stride) {
      stride = st.stride;
      foot = planner.plan().next_footstep();
      psi = planner.plan().strides[1].heading;
    }
    const Eigen::Matrix3d R = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    PlannerInput in;
    in.time = t;
    in.time_in_stride = st.time_in_stride;
    in.stance = st.stance;
    in.stance_foot = foot;
    in.stance_heading = psi;
    in.z0.head<3>() = R.transpose() * (p - foot);
    in.z0.tail<3>() = R.transpose() * v;
    in.command.vx = vx;
    in.command.turning_rate = turn;
    const double c0 = cpu_now();
    const PlannerResult r = planner.plan(in);
    const double c1 = cpu_now();
    if (t > 2 * T) {  // skip the start-up from standing
      s.t.push_back(r.total_seconds);
      s.cpu.push_back(c1 - c0);
      s.iters.push_back(r.iterations);
    }
    if (!r.ok()) ++s.failures;
    const double z = p.z() - foot.z(), w = std::sqrt(g / z);
    for (int d = 0; d < 2; ++d) {
      const double x0 = p[d] - foot[d], v0 = v[d];
      p[d] = foot[d] + x0 * std::cosh(w * tick) + v0 / w * std::sinh(w * tick);
      v[d] = x0 * w * std::sinh(w * tick) + v0 * std::cosh(w * tick);
    }
    t += tick;
    com.push_back(p);
  }
  const int cycle = static_cast<int>(std::lround(2 * T / tick));
  if (static_cast<int>(com.size()) > cycle) s.speed = (com.back() - com[com.size() - 1 - cycle]).head<2>().norm() / (2 * T);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  double tick = 0.01, duration = 6.0, vx = 0.5, turn = 0.0;
  std::string solver = "ipopt";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--tick")) tick = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--duration")) duration = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--vx")) vx = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--turn")) turn = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--solver")) solver = argv[i + 1];
  }
  auto& reg = plugin::Registry::global();
  auto robot = reg.create<robot::Robot>("cassie");
  std::printf("ROM planner, closed-loop ROM-only run: tick %.3f s, %.1f s, vx %.2f m/s, turn %.2f rad/s "
              "(times: whole plan() call, after the first two strides)\n", tick, duration, vx, turn);
  {
    auto solver = reg.create<optim::NlpSolver>("ipopt", {{"tol", 1e-2}, {"print_level", 0}});
    Trivial tr;
    std::vector<double> w, c;
    for (int i = 0; i < 200; ++i) {
      const double c0 = cpu_now();
      const optim::NlpResult r = solver->solve(tr, optim::NlpStart(Eigen::VectorXd::Constant(1, 0.0)));
      c.push_back(cpu_now() - c0);
      w.push_back(r.wall_time);
    }
    std::printf("ipopt plugin fixed cost (1-variable problem, 200 solves): wall median %.3f ms p99 %.3f ms, "
                "CPU median %.3f ms\n", 1e3 * pct(w, 0.5), 1e3 * pct(w, 0.99), 1e3 * pct(c, 0.5));
  }
  std::printf("%-12s %-5s %-7s %5s %9s %9s %9s %9s %9s %5s %4s %6s\n", "rom", "start", "hessian", "plans", "wall med",
              "wall p99", "wall max", "cpu med", "cpu p99", "iters", "fail", "speed");
  if (duration <= 0) return 0;  // the fixed-cost line only
  for (int order : {2, 4}) {
    trajopt::LipRomConfig cfg;
    cfg.embedding_order = 2;
    cfg.dynamics_order = order;
    const rom::Rom rom = trajopt::lip_rom(*robot, cfg);
    for (bool exact : {true, false})
      for (bool warm : {false, true}) {
        RomPlannerOptions opt;
        if (solver != "ipopt") {
          if (!exact) continue;  // a Hessian-free solver: one row per start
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
                    exact ? "exact" : "lbfgs", s.t.size(), 1e3 * pct(s.t, 0.5), 1e3 * pct(s.t, 0.99),
                    1e3 * pct(s.t, 1.0), 1e3 * pct(s.cpu, 0.5), 1e3 * pct(s.cpu, 0.99), pct(it, 0.5), s.failures, s.speed);
        std::fflush(stdout);
      }
  }
  return 0;
}
