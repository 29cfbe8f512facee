// ROM planner solve times over a closed-loop ROM-only run: the LIP itself walks (exact
// integration between ticks) under the planner, re-planning every tick; cold (no warm start) vs
// warm (primal + dual from the previous plan), exact Hessian vs Ipopt's L-BFGS, for the LIP in
// the Table I bases of lip_rom() on Cassie (dynamics monomials of order 2 and 4).
// Needs the plugins cassie, ipopt, monomial, lip_dynamics, composite.
// `bench_rom_planner [--tick S] [--duration S] [--vx V] [--turn W] [--solver ipopt|sqp|nlopt]
//  [--ipopt JSON (extra solver options, also for sqp)] [--warm-exact-only 1]`
// With --solver sqp: the dense SQP plugin (tol 1e-2, constr_viol_tol 1e-4; without a Hessian it
// uses damped BFGS, the row "bfgs").
// `bench_rom_planner --replay RESULT_DIR --rom ROM.json [--stride S] [--start S]`: the general-ROM
// planner (trajopt/hybrid_planner.h) and, for a ROM whose embedding is the CoM relative to the
// stance foot, the CoM planner side by side on the same states: every 10 ms of a `simulate`
// result's trajectory.csv (rom_mpc's FSM: left stance first, strides of S s from the start
// phase's end), each planner warm-started from its own previous plan, toward the ROM file's gait
// library. `--hybrid JSON`: HybridPlannerOptions (e.g. {"solver": "sqp"}). `--verbose 1`: a line per
// general plan that failed or took over 20 iterations (its time, phase and the solver's message).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <time.h>

#include <fstream>
#include <sstream>

#include "romopt/control/lip_walk.h"
#include "romopt/control/walking_fsm.h"
#include "romopt/multibody/multibody.h"
#include "romopt/trajopt/hybrid_planner.h"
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

/// The replay: both planners on the states of a simulate result (see the file comment).
int replay(const std::string& dir, const std::string& rom_file, double stride, double start, const nlohmann::json& hopt,
           bool verbose) {
  auto& reg = plugin::Registry::global();
  std::shared_ptr<const robot::Robot> robot = reg.create<robot::Robot>("cassie");
  auto rom = std::make_shared<const rom::Rom>(rom::Rom::load(rom_file));
  auto library = std::make_shared<const GaitLibrary>(GaitLibrary::load(rom_file));
  std::ifstream in(dir + "/trajectory.csv");
  if (!in) {
    std::fprintf(stderr, "no %s/trajectory.csv\n", dir.c_str());
    return 2;
  }
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) names.push_back(c);
  }
  auto column = [&](const std::string& n) {
    return static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const int nq = robot->nq(), nv = robot->nv();
  const int cq = column("q_base_x"), cv = column("v_base_vx"), cc = column("command_forward_velocity");
  struct Row {
    double t, vx;
    Eigen::VectorXd q, v;
  };
  std::vector<Row> rows;
  double next = start;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> x;
    for (std::string c; std::getline(ss, c, ',');) x.push_back(std::atof(c.c_str()));
    if (x.empty() || x[0] < next - 1e-9) continue;
    next = x[0] + 0.01;
    Row r{x[0], x[cc], Eigen::Map<Eigen::VectorXd>(&x[cq], nq), Eigen::Map<Eigen::VectorXd>(&x[cv], nv)};
    rows.push_back(r);
  }
  std::printf("replay of %s (%zu states every 10 ms from t = %.2f s), ROM %s\n", dir.c_str(), rows.size(), start,
              rom_file.c_str());
  const auto& model = robot->model();
  multibody::Data<double> d(model);
  const WalkingFsm fsm(stride, Side::kLeft, start);
  trajopt::HybridPlannerOptions ho = trajopt::HybridPlannerOptions::from_json(hopt, "--hybrid");
  ho.stride_duration = stride;
  std::printf("general planner options %s\n", hopt.dump().c_str());
  trajopt::HybridPlanner hybrid(robot, rom, library, ho);
  std::unique_ptr<RomPlanner> com;
  try {
    RomPlannerOptions co;
    co.stride_duration = stride;
    com = std::make_unique<RomPlanner>(*rom, co);
    com->set_gait_library(std::make_shared<GaitLibrary>(*library));
  } catch (const std::exception& e) {
    std::printf("CoM planner: %s\n", e.what());
  }
  const auto& hp = hybrid.problem();
  std::printf("general planner NLP: n %d, m %d, Jacobian nnz %d\n", hp.num_variables(), hp.num_constraints(),
              hp.jacobian_structure().nnz());
  std::vector<double> hw, hc, cw, ccpu;
  int hit = 0, cit = 0, hfail = 0, cfail = 0;
  for (const Row& r : rows) {
    const WalkingFsmState st = fsm.state(r.t);
    trajopt::HybridPlannerInput hi;
    hi.q = r.q;
    hi.v = r.v;
    hi.stance = st.stance;
    hi.time_in_stride = st.time_in_stride;
    hi.forward_velocity = r.vx;
    hi.pelvis_height = 1.0;
    const int foot = hp.foot(st.stance);
    const Eigen::Vector3d sf = hp.foot_centre(foot, r.q);
    hi.ground_offset = sf.z();
    trajopt::HybridPlan plan;
    double c0 = cpu_now();
    auto t0 = std::chrono::steady_clock::now();
    const optim::NlpResult res = hybrid.plan(hi, plan);
    hw.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    hc.push_back(cpu_now() - c0);
    hit += res.iterations;
    hfail += !res.ok();
    if (verbose && (!res.ok() || res.iterations > 20))
      std::printf("t %.3f  in stride %.3f  %s after %d iterations%s\n", r.t, st.time_in_stride,
                  optim::to_string(res.status), res.iterations, res.ok() ? "" : ("; " + res.message).c_str());
    if (com) {
      multibody::forwardKinematics<double>(model, d, r.q, r.v);
      PlannerInput ci;
      ci.time = r.t;
      ci.time_in_stride = st.time_in_stride;
      ci.stance = st.stance;
      ci.stance_foot = sf;
      ci.z0.resize(6);
      ci.z0 << multibody::centerOfMass<double>(model, d) - sf, multibody::centerOfMassVelocity<double>(model, d);
      ci.command.vx = r.vx;
      ci.command.com_height = ci.z0[2];
      ci.command.pelvis_height = 1.0;
      c0 = cpu_now();
      const PlannerResult cr = com->plan(ci);
      cw.push_back(cr.total_seconds);
      ccpu.push_back(cpu_now() - c0);
      cit += cr.iterations;
      cfail += !cr.ok();
    }
  }
  std::printf("%-16s %5s %9s %9s %9s %9s %9s %6s %5s\n", "planner", "plans", "wall med", "wall p99", "wall max", "cpu med",
              "cpu p99", "iters", "fail");
  auto row = [&](const char* name, const std::vector<double>& w, const std::vector<double>& c, int it, int fail) {
    if (w.empty()) return;
    std::printf("%-16s %5zu %9.3f %9.3f %9.3f %9.3f %9.3f %6.2f %5d\n", name, w.size(), 1e3 * pct(w, 0.5), 1e3 * pct(w, 0.99),
                1e3 * pct(w, 1.0), 1e3 * pct(c, 0.5), 1e3 * pct(c, 0.99), static_cast<double>(it) / w.size(), fail);
  };
  row("general (hybrid)", hw, hc, hit, hfail);
  row("CoM planner", cw, ccpu, cit, cfail);
  return 0;
}

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; i += 2)
    if (!std::strcmp(argv[i], "--replay")) {
      std::string rom;
      double stride = 0.35, start = 0.4;
      nlohmann::json hopt = nlohmann::json::object();
      bool verbose = false;
      for (int k = 1; k + 1 < argc; k += 2) {
        if (!std::strcmp(argv[k], "--rom")) rom = argv[k + 1];
        else if (!std::strcmp(argv[k], "--stride")) stride = std::atof(argv[k + 1]);
        else if (!std::strcmp(argv[k], "--start")) start = std::atof(argv[k + 1]);
        else if (!std::strcmp(argv[k], "--hybrid")) hopt = nlohmann::json::parse(argv[k + 1]);
        else if (!std::strcmp(argv[k], "--verbose")) verbose = std::atoi(argv[k + 1]) != 0;
      }
      return replay(argv[i + 1], rom, stride, start, hopt, verbose);
    }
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
