// Walking trajectory optimization: solve times of the five-link and Cassie, full model (R1) and
// with the LIP embedded (R2), cold from the nominal gait and warm from a nearby task's solution
// (r2w, r1w: moved by the nominal gait's change, as the studies do; r2p: the same point unmoved).
// Prints one line per solve; `bench_trajopt [--robot five_link|cassie] [--print-level N] [--ipopt JSON] [--central-differences]
// [--solves r1c,r2c,r2w,r2p,r1w] [--threads N] [--near JSON]`
// (--near: the nearby task's offsets from the centre task, e.g. '{"stride_length": 0.07}';
// default: stride +3 cm on Cassie, +1.5 cm on the five-link; a warm line's `start` is the time to
// move the start, the new task's nominal gait, not included in `wall`)
// (N: WalkingOptions::threads, 0 automatic (the default), 1 no threads; `cpu` is the process's CPU
// time during the solve, all threads together)
// (the Hessian by central instead of the default forward differences; `--ipopt '{"hessian_approximation":
// "limited-memory"}'` for Ipopt's L-BFGS; the five-link's defaults below are overridden the same way,
// e.g. `--ipopt '{"kkt_solver": "mumps", "mu_strategy": "monotone"}'` for Ipopt's own).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <cstring>
#include <string>

#include "romopt/optim/nlp_solver.h"
#include "romopt/plugin/registry.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_solution.h"
#include "romopt/trajopt/warm_start.h"

using namespace romopt;
using namespace romopt::trajopt;

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double g_cpu0 = 0;

void report(const char* label, const WalkingProblem& p, const WalkingSolution& s, double ref_cost) {
  const double cpu = cpu_seconds() - g_cpu0;
  std::printf("%-34s %-10s iters %4d  wall %8.3f s  cpu %8.3f s  threads %d  hessian %4d x = %7.3f s  cost %.9g  ratio %6.3f  viol %.1e (%s)  drift q %.1e v %.1e\n",
              label, optim::to_string(s.result.status), s.result.iterations, s.solve_seconds, cpu, p.threads(), p.hessian_calls(),
              p.hessian_seconds(), s.cost, ref_cost > 0 ? s.cost / ref_cost : 1.0, s.violation.max,
              s.violation.where.c_str(), s.drift.q, s.drift.v);
  if (s.result.details.value("kkt_solver", "") == "block_ldl")
    std::printf("%-34s kkt_solver block_ldl, %d factorizations fell back to MUMPS, %d analyses made again\n", "",
                s.result.details.value("kkt_fallbacks", 0), s.result.details.value("kkt_reanalyses", 0));
  std::fflush(stdout);
}

bool g_forward = true;
std::string g_solves = "r1c,r2c,r2w,r1w";
nlohmann::json g_near = nullptr;
int g_threads = 0;  // which solves (a warm one needs its cold one)
bool wanted(const char* s) { return g_solves.find(s) != std::string::npos; }

void run(const std::string& robot_name, int print_level, const nlohmann::json& extra) {
  auto& reg = plugin::Registry::global();
  std::shared_ptr<const robot::Robot> robot = reg.create<robot::Robot>(robot_name);
  const bool cassie = robot_name == "cassie";
  nlohmann::json so = {{"tol", 1e-6}, {"print_level", print_level}, {"max_iter", 3000}, {"constr_viol_tol", 1e-8}, {"bound_relax_factor", 1e-10}};
  // Five-link: limited_memory_aug_solver = extended. Ipopt 3.11's default (sherman-morrison) does
  // 2 x history extra MUMPS backsolves per iteration for the L-BFGS low-rank term; the extended
  // augmented system puts it into the one factorization: 1.5-2x faster on the five-link, but 2x
  // slower on Cassie (dense columns of 2073 rows), so Cassie keeps the default (docs/notes/2026-12-trajopt.md).
  if (!cassie) so["limited_memory_aug_solver"] = "extended";
  // Five-link: the project's KKT solver and Ipopt's adaptive barrier parameter (Mehrotra's
  // probing with an affine corrector), as in experiments/trajopt_five_link.json: 25/23 -> 17/12
  // iterations for R1/R2 cold, and a linear solve four times cheaper (docs/notes/2026-12-trajopt.md, "The
  // five-link's cold solve under 100 ms"). On Cassie the barrier options double the iterations,
  // and Cassie keeps MUMPS (docs/trajopt.md, "The linear solver"; `--ipopt '{"kkt_solver":
  // "block_ldl"}'` compares).
  if (!cassie) {
    so["kkt_solver"] = "block_ldl";
    so["mu_strategy"] = "adaptive";
    so["mu_oracle"] = "probing";
    so["corrector_type"] = "affine";
  }
  so.update(extra);
  auto solver = reg.create<optim::NlpSolver>("ipopt", so);
  Task task;
  task.stride_length = cassie ? 0.0 : 0.25;
  task.duration = cassie ? 0.35 : 0.4;
  if (cassie) task.pelvis_height = 0.95;
  Task near = task;
  near.stride_length += cassie ? 0.03 : 0.015;
  if (!g_near.is_null()) {
    near = task;
    for (int i = 0; i < Task::kNumParameters; ++i) {
      const char* name = Task::parameter_names()[i];
      if (!g_near.contains(name)) continue;
      const double base = std::isnan(task.parameter(i)) ? 0.0 : task.parameter(i);
      near.set_parameter(i, base + g_near[name].get<double>());
    }
  }
  WalkingOptions opt = WalkingOptions::defaults_for(*robot);
  opt.threads = g_threads;
  auto lip = std::make_shared<const rom::Rom>(lip_rom(*robot, {2, 2, rom::Trainable::kBoth}));

  const auto tc0 = std::chrono::steady_clock::now();
  WalkingProblem pt(robot, task, opt);  // evaluation timings (its own counters)
  if (!g_forward) pt.set_hessian_differences(WalkingProblem::HessianDifferences::kCentral);
  const double construct_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tc0).count();
  {
    const Eigen::VectorXd x0 = nominal_gait(pt);
    Eigen::VectorXd g(pt.num_constraints()), jv(pt.jacobian_structure().nnz());
    Eigen::VectorXd x = x0;
    const int reps = 50;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < reps; ++i) {
      x(0) = x0(0) + 1e-9 * i;  // defeat the cache
      pt.constraints(x, g);
    }
    auto t1 = std::chrono::steady_clock::now();
    for (int i = 0; i < reps; ++i) {
      x(0) = x0(0) + 1e-9 * i;
      pt.jacobian(x, jv);
    }
    auto t2 = std::chrono::steady_clock::now();
    Eigen::VectorXd lam = Eigen::VectorXd::Constant(pt.num_constraints(), 0.5), hv(pt.hessian_structure().nnz());
    const int hreps = 5;
    for (int i = 0; i < hreps; ++i) pt.hessian(x, 1.0, lam, hv);
    auto t3 = std::chrono::steady_clock::now();
    std::printf("%s: n %d, m %d, jacobian nnz %d, hessian nnz %d; construction %.1f ms; constraints %.3f ms, "
                "constraints+jacobian %.3f ms, hessian %.2f ms\n",
                robot_name.c_str(), pt.num_variables(), pt.num_constraints(), static_cast<int>(jv.size()),
                static_cast<int>(hv.size()), construct_ms, std::chrono::duration<double, std::milli>(t1 - t0).count() / reps,
                std::chrono::duration<double, std::milli>(t2 - t1).count() / reps,
                std::chrono::duration<double, std::milli>(t3 - t2).count() / hreps);
  }
  WalkingProblem r1(robot, task, opt);
  if (!g_forward) r1.set_hessian_differences(WalkingProblem::HessianDifferences::kCentral);
  WalkingSolution s1;
  if (wanted("r1")) {
    g_cpu0 = cpu_seconds();
    s1 = solve_walking(r1, *solver, optim::NlpStart(nominal_gait(r1)));
    report((robot_name + " R1 cold").c_str(), r1, s1, s1.cost);
  }
  WalkingProblem r2(robot, task, opt, lip);
  if (!g_forward) r2.set_hessian_differences(WalkingProblem::HessianDifferences::kCentral);
  WalkingSolution s2;
  if (wanted("r2")) {
    g_cpu0 = cpu_seconds();
    s2 = solve_walking(r2, *solver, optim::NlpStart(nominal_gait(r2)));
    report((robot_name + " R2 cold").c_str(), r2, s2, s1.cost);
  }
  // A warm start from `from` (solved for `task`) to `p`: moved (as the studies do) or not.
  auto warm_start = [&](const WalkingProblem& from_problem, const WalkingSolution& from, const WalkingProblem& p,
                        bool moved, double& start_seconds) {
    const WarmStart w = WarmStart::of(task, from.result, moved ? nominal_configurations(from_problem) : Eigen::VectorXd());
    const auto t1 = std::chrono::steady_clock::now();  // (the studies keep the old task's with its solution)
    const optim::NlpStart s = w.start_for(p, moved ? nominal_configurations(p) : Eigen::VectorXd());
    start_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    return s;
  };
  for (const char* kind : {"r2w", "r2p"}) {
    if (!wanted(kind)) continue;
    const bool moved = std::string(kind) == "r2w";
    WalkingProblem r2w(robot, near, opt, lip);
    if (!g_forward) r2w.set_hessian_differences(WalkingProblem::HessianDifferences::kCentral);
    double start_s = 0;
    const optim::NlpStart st = warm_start(r2, s2, r2w, moved, start_s);
    g_cpu0 = cpu_seconds();
    const WalkingSolution s3 = solve_walking(r2w, *solver, st);
    report((robot_name + (moved ? " R2 warm (nearby task)" : " R2 warm, unmoved")).c_str(), r2w, s3, s1.cost);
    std::printf("%-34s start %.3f s\n", "", start_s);
  }
  if (wanted("r1w")) {
    WalkingProblem r1w(robot, near, opt);
    if (!g_forward) r1w.set_hessian_differences(WalkingProblem::HessianDifferences::kCentral);
    double start_s = 0;
    const optim::NlpStart st = warm_start(r1, s1, r1w, true, start_s);
    g_cpu0 = cpu_seconds();
    const WalkingSolution s4 = solve_walking(r1w, *solver, st);
    report((robot_name + " R1 warm (nearby task)").c_str(), r1w, s4, s4.cost);
    std::printf("%-34s start %.3f s\n", "", start_s);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string only;
  int print_level = 0;
  nlohmann::json extra = nlohmann::json::object();
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--robot") && i + 1 < argc) only = argv[++i];
    else if (!std::strcmp(argv[i], "--print-level") && i + 1 < argc) print_level = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--central-differences")) g_forward = false;
    else if (!std::strcmp(argv[i], "--forward-differences")) g_forward = true;
    else if (!std::strcmp(argv[i], "--solves") && i + 1 < argc) g_solves = argv[++i];
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) g_threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--ipopt") && i + 1 < argc) extra = nlohmann::json::parse(argv[++i]);
    else if (!std::strcmp(argv[i], "--near") && i + 1 < argc) g_near = nlohmann::json::parse(argv[++i]);
  }
  try {
    for (const char* r : {"five_link", "cassie"})
      if (only.empty() || only == r) run(r, print_level, extra);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_trajopt: %s\n", e.what());
    return 1;
  }
  return 0;
}
