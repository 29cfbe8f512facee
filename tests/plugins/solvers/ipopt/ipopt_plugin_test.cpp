// ipopt plugin specifics: option pass-through and validation against Ipopt's registered options,
// time limit, Ipopt's timing system calls only where its times are read, fixed-variable multipliers, reuse of Ipopt's objects between solves of one shape, and
// the qp_solver factory.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <iomanip>
#include <vector>

#include "nlp_test_problems.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/optim/qp_solver.h"
#include "romopt/plugin/registry.h"

// getrusage for the whole test process (exported: CMakeLists.txt), counting its calls: Ipopt's
// own CpuTime and SysTime make one each.
std::atomic<long> g_getrusage_calls{0};
extern "C" __attribute__((visibility("default"))) int getrusage(int who, rusage* usage) noexcept {
  g_getrusage_calls.fetch_add(1);
  return static_cast<int>(syscall(SYS_getrusage, who, usage));
}

namespace romopt::optim::testing {
namespace {

plugin::Registry& reg() {
  static plugin::Registry* r = [] {
    auto* x = new plugin::Registry();
    x->load_file(std::string(ROMOPT_BUILD_PLUGIN_DIR) + "/romopt_nlp_solver_ipopt.so");
    return x;
  }();
  return *r;
}

std::string error_of(const nlohmann::json& options) {
  try {
    reg().create<NlpSolver>("ipopt", options, "exp.json:/solver");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(IpoptOptions, UnknownKeyIsAnErrorNamingKeyAndSolver) {
  const std::string e = error_of({{"tol", 1e-9}, {"max_itre", 10}});
  EXPECT_NE(e.find("max_itre"), std::string::npos) << e;
  EXPECT_NE(e.find("ipopt"), std::string::npos) << e;
  EXPECT_NE(e.find("exp.json:/solver/options/max_itre"), std::string::npos) << e;
}

TEST(IpoptOptions, TypesAndRangesAreChecked) {
  EXPECT_NE(error_of({{"max_iter", "many"}}).find("max_iter"), std::string::npos);
  EXPECT_NE(error_of({{"max_iter", 2.5}}).find("integer"), std::string::npos);
  EXPECT_NE(error_of({{"tol", "small"}}).find("number"), std::string::npos);
  EXPECT_NE(error_of({{"tol", -1.0}}).find("range"), std::string::npos);
  EXPECT_NE(error_of({{"mu_strategy", "sometimes"}}).find("allowed"), std::string::npos);
  EXPECT_NE(error_of({{"time_limit", -1}}).find("time_limit"), std::string::npos);
}

TEST(IpoptOptions, ValidOptionsPassThrough) {
  EXPECT_EQ(error_of({{"tol", 1e-9},
                      {"max_iter", 100},
                      {"mu_strategy", "adaptive"},
                      {"print_level", 0},
                      {"check_derivatives_for_naninf", true},
                      {"time_limit", 10}}),
            "");
  // max_iter really reaches Ipopt.
  auto s = reg().create<NlpSolver>("ipopt", {{"max_iter", 2}});
  TestNlp nlp(problem("hs071"));
  const NlpResult r = s->solve(nlp, NlpStart(problem("hs071").x0));
  EXPECT_EQ(r.status, NlpStatus::kIterationLimit) << r.message;
  EXPECT_EQ(r.iterations, 2);
}

TEST(IpoptOptions, DeclaredOptionsAreListed) {
  const auto& d = reg().descriptor("nlp_solver", "ipopt");
  EXPECT_TRUE(d.open_options);
  bool has_time_limit = false;
  for (const auto& o : d.options) has_time_limit |= o.name == "time_limit";
  EXPECT_TRUE(has_time_limit);
}

/// A problem slow per iteration, to trigger the wall-clock limit.
struct SlowHs071 : TestNlp {
  using TestNlp::TestNlp;
  bool on_iteration(const NlpIteration&) const override {
    const auto t = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t < std::chrono::milliseconds(20)) {
    }
    return true;
  }
};

TEST(IpoptSolver, WallClockTimeLimit) {
  auto s = reg().create<NlpSolver>("ipopt", {{"time_limit", 0.05}});
  SlowHs071 nlp(problem("hs071"));
  const NlpResult r = s->solve(nlp, NlpStart(problem("hs071").x0));
  EXPECT_EQ(r.status, NlpStatus::kTimeLimit) << r.message;
  EXPECT_LT(r.wall_time, 1.0);
}

// Ipopt times each step of a solve with getrusage calls; the plugin's CpuTime and SysTime
// (ipopt_timing.h) make none unless a solve's options read Ipopt's times, and the solves agree to
// the last digit either way.
TEST(IpoptSolver, ItsTimingMakesNoSystemCallUnlessItsTimesAreRead) {
  TestNlp nlp(problem("hs071"));
  auto solve = [&](const nlohmann::json& options, long& calls) {
    auto s = reg().create<NlpSolver>("ipopt", options);
    const long before = g_getrusage_calls.load();
    NlpResult r = s->solve(nlp, NlpStart(problem("hs071").x0));
    calls = g_getrusage_calls.load() - before;
    return r;
  };
  long quiet = -1, timed = -1, limited = -1;
  const NlpResult a = solve(nlohmann::json::object(), quiet);
  const NlpResult b = solve({{"print_timing_statistics", "yes"}, {"print_level", 0}}, timed);
  const NlpResult c = solve({{"max_cpu_time", 100.0}}, limited);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << a.message << b.message << c.message;
  EXPECT_EQ(quiet, 0);
  // two per timed task's start and end, dozens of tasks per iteration
  EXPECT_GT(timed, 20 * a.iterations);
  EXPECT_GT(limited, 20 * a.iterations);
  EXPECT_EQ(a.iterations, c.iterations);
  EXPECT_EQ(a.x, c.x);
  EXPECT_EQ(a.lambda_g, c.lambda_g);
}

TEST(IpoptSolver, FixedVariableMultiplierIsRecovered) {
  // HS071 with x1 fixed at 1 (its active bound): λ_x,1 must equal the free problem's −1.0879.
  TestProblem p = problem("hs071");
  p.x_ub[0] = 1.0;
  TestNlp nlp(p);
  auto s = reg().create<NlpSolver>("ipopt", {{"tol", 1e-12}});
  const NlpResult r = s->solve(nlp, NlpStart(p.x0));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.x[1], p.x_star[1], 1e-6);
  EXPECT_NEAR(r.lambda_x[0], p.lambda_x_star[0], 1e-6);
  EXPECT_NEAR(r.lambda_g[0], p.lambda_g_star[0], 1e-6);
}

TEST(IpoptSolver, DetailsAndJson) {
  auto s = reg().create<NlpSolver>("ipopt");
  TestNlp nlp(problem("hs035"));
  const NlpResult r = s->solve(nlp, NlpStart(problem("hs035").x0));
  ASSERT_TRUE(r.ok());
  const auto j = to_json(r);
  EXPECT_EQ(j["status"], "solved");
  EXPECT_EQ(j["details"]["native_status"], "Solve_Succeeded");
  EXPECT_EQ(j["details"]["multipliers"], "solver");
  EXPECT_EQ(j["lambda_g"].size(), 1u);
}

// kkt_solver "block_ldl": the project's block LDLT through Ipopt's MA27 loader (with MUMPS as its
// fall-back) reaches the same optimum as MUMPS on every optimal conformance problem, and says so
// in the details. A bad value is an error naming the key.
TEST(IpoptKktSolver, BlockLdlReachesMumpssOptimaOnTheConformanceProblems) {
  EXPECT_NE(error_of({{"kkt_solver", "ma57"}}).find("exp.json:/solver/options/kkt_solver"), std::string::npos);
  EXPECT_NE(error_of({{"kkt_solver", "ma57"}}).find("block_ldl"), std::string::npos);
  EXPECT_EQ(error_of({{"kkt_solver", "block_ldl"}}), "");
  auto mumps = reg().create<NlpSolver>("ipopt", {{"tol", 1e-10}});
  auto ldl = reg().create<NlpSolver>("ipopt", {{"tol", 1e-10}, {"kkt_solver", "block_ldl"}});
  int compared = 0;
  for (const TestProblem& p : optimal_problems()) {
    TestNlp a(p), b(p);
    const NlpResult ra = mumps->solve(a, NlpStart(p.x0));
    const NlpResult rb = ldl->solve(b, NlpStart(p.x0));
    if (!ra.ok()) continue;
    ASSERT_TRUE(rb.ok()) << p.name << ": " << rb.message;
    EXPECT_EQ(rb.details["kkt_solver"], "block_ldl") << p.name;
    ASSERT_TRUE(rb.details.contains("kkt_fallbacks")) << p.name;
    EXPECT_EQ(rb.details["kkt_fallbacks"], 0) << p.name;
    EXPECT_EQ(rb.details["kkt_reanalyses"], 0) << p.name;  // the first analysis holds: today's factors
    EXPECT_LT((ra.x - rb.x).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + ra.x.lpNorm<Eigen::Infinity>())) << p.name;
    EXPECT_NEAR(ra.f, rb.f, 1e-7 * (1 + std::abs(ra.f))) << p.name;
    ++compared;
  }
  EXPECT_GE(compared, 5);
  EXPECT_EQ(mumps->solve(*std::make_unique<TestNlp>(problem("hs071")), NlpStart(problem("hs071").x0)).details["kkt_solver"],
            "mumps");
}

// reuse_structure: a solve whose problem has the previous solve's dimensions, sparsity, bound
// pattern and options reuses Ipopt's algorithm and MUMPS's symbolic factorization
// (ReOptimizeTNLP). It must reach what a fresh build reaches from the same start (the same status
// and iterations, the iterate within 1e-9 where both solve to tol 1e-10: some state carries in
// Ipopt's objects, a repeated Rosenbrock ends 1.6e-12 away), say when it reused, and rebuild
// whenever the shape differs (another problem, a variable fixed, a bound dropped, a warm start
// with duals after a cold one). Off by default.
void expect_reuse_reaches_a_fresh_build(const std::string& kkt_solver) {
  SCOPED_TRACE("kkt_solver " + kkt_solver);
  auto reusing = reg().create<NlpSolver>("ipopt", {{"tol", 1e-10}, {"reuse_structure", true}, {"kkt_solver", kkt_solver}});
  auto fresh = reg().create<NlpSolver>("ipopt", {{"tol", 1e-10}, {"kkt_solver", kkt_solver}});
  TestProblem fixed = problem("hs071");
  fixed.x_ub[0] = 1.0;  // x1 fixed: Ipopt removes it, another shape
  TestProblem unbounded = problem("hs071");
  unbounded.x_lb[2] = -kNlpBoundInf;  // one bound fewer
  std::vector<TestProblem> sequence;
  for (const TestProblem& p : optimal_problems()) sequence.push_back(p), sequence.push_back(p);
  const TestProblem& hs071 = problem("hs071");
  sequence.insert(sequence.end(), {hs071, hs071, fixed, fixed, unbounded, hs071});
  auto close = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return a.size() == b.size() && (a - b).lpNorm<Eigen::Infinity>() <= 1e-9 * (1 + b.lpNorm<Eigen::Infinity>());
  };
  int reused = 0;
  for (size_t k = 0; k < sequence.size(); ++k) {
    const TestProblem& p = sequence[k];
    // the repeat starts elsewhere, so that it is a new solve and not a replay of the first
    const bool repeat = k > 0 && p.name == sequence[k - 1].name && p.x_lb == sequence[k - 1].x_lb &&
                        p.x_ub == sequence[k - 1].x_ub;
    NlpStart start(repeat ? Eigen::VectorXd(p.x0 + 0.01 * Eigen::VectorXd::Ones(p.n)) : p.x0);
    start.x0 = start.x0.cwiseMax(p.x_lb).cwiseMin(p.x_ub);
    TestNlp a(p), b(p);
    const NlpResult ra = reusing->solve(a, start), rb = fresh->solve(b, start);
    SCOPED_TRACE(p.name + " (solve " + std::to_string(k) + ")");
    EXPECT_EQ(rb.details["reused_structure"], false);
    const bool same_dims = k > 0 && p.n == sequence[k - 1].n && p.m == sequence[k - 1].m;
    if (repeat) {
      EXPECT_EQ(ra.details["reused_structure"], true);
    } else if (!same_dims || p.name == sequence[k - 1].name) {
      EXPECT_EQ(ra.details["reused_structure"], false);
    }
    reused += ra.details["reused_structure"].get<bool>();
    EXPECT_EQ(ra.status, rb.status);
    EXPECT_EQ(ra.iterations, rb.iterations);
    EXPECT_TRUE(close(ra.x, rb.x)) << (ra.x - rb.x).transpose();
    EXPECT_TRUE(close(ra.lambda_g, rb.lambda_g)) << (ra.lambda_g - rb.lambda_g).transpose();
    EXPECT_TRUE(close(ra.lambda_x, rb.lambda_x)) << (ra.lambda_x - rb.lambda_x).transpose();
    if (ra.ok() && p.x_lb == problem(p.name).x_lb && p.x_ub == problem(p.name).x_ub) {
      EXPECT_LT((ra.x - p.x_star).lpNorm<Eigen::Infinity>(), 1e-5 * (1 + p.x_star.lpNorm<Eigen::Infinity>()));
    }
  }
  EXPECT_GE(reused, static_cast<int>(optimal_problems().size()) + 2);
  // a warm start with duals builds the warm-start initializer: another shape, then reused
  TestNlp a(hs071), b(hs071);
  const NlpResult cold = reusing->solve(a, NlpStart(hs071.x0));
  NlpStart warm(cold.x);
  warm.lambda_g = cold.lambda_g;
  warm.lambda_x = cold.lambda_x;
  const NlpResult w1 = reusing->solve(a, warm), w2 = reusing->solve(a, warm), wf = fresh->solve(b, warm);
  EXPECT_EQ(w1.details["reused_structure"], false);
  EXPECT_EQ(w2.details["reused_structure"], true);
  EXPECT_TRUE(close(w1.x, wf.x));
  EXPECT_TRUE(close(w2.x, wf.x));
  EXPECT_EQ(w2.iterations, wf.iterations);
}

TEST(IpoptSolver, ReusedStructureReachesWhatAFreshBuildReaches) {
  EXPECT_NE(error_of({{"reuse_structure", 1}}).find("exp.json:/solver/options/reuse_structure"), std::string::npos);
  EXPECT_NE(error_of({{"warm_start_same_structure", "yes"}}).find("reuse_structure"), std::string::npos);
  expect_reuse_reaches_a_fresh_build("mumps");
  expect_reuse_reaches_a_fresh_build("block_ldl");
}

// NlpIteration::regularization carries Ipopt's δw: finite and >= 0 at every iteration, and
// positive where a nonconvex problem needs it.
struct RecordingNlp : TestNlp {
  using TestNlp::TestNlp;
  mutable std::vector<double> regularization;
  bool on_iteration(const NlpIteration& it) const override {
    regularization.push_back(it.regularization);
    return true;
  }
};

TEST(IpoptSolver, IterationsReportTheHessianRegularization) {
  auto s = reg().create<NlpSolver>("ipopt", {{"tol", 1e-10}});
  int iterations = 0, regularized = 0;
  for (const TestProblem& p : optimal_problems()) {
    RecordingNlp nlp(p);
    s->solve(nlp, NlpStart(p.x0));
    for (double r : nlp.regularization) {
      EXPECT_TRUE(std::isfinite(r) && r >= 0) << p.name << ": " << r;
      regularized += r > 0;
    }
    iterations += static_cast<int>(nlp.regularization.size());
  }
  EXPECT_GT(iterations, 20);
  EXPECT_GT(regularized, 0);  // some conformance problems are nonconvex (15 of 150 iterations here)
}

TEST(IpoptQp, SolvesEqualityInequalityBoundQp) {
  // min ½(x1² + 2x2² + 3x3²) + x1 + x2 + x3, x1+x2+x3 = 1, x1 − x2 = 0 (the eq_qp problem), plus
  // a non-binding inequality and bounds: same solution and multipliers.
  QpProblem q(3, 2, 1);
  q.H.diagonal() << 1, 2, 3;
  q.g << 1, 1, 1;
  q.A_eq << 1, 1, 1, 1, -1, 0;
  q.b_eq << 1, 0;
  q.C << 1, 0, -1;
  q.l_in << -10;
  q.u_in << 10;
  q.lx = Eigen::VectorXd::Constant(3, -5);
  q.ux = Eigen::VectorXd::Constant(3, 5);
  auto s = reg().create<QpSolver>("ipopt");
  const QpResult r = s->solve(q);
  ASSERT_EQ(r.status, QpStatus::kSolved) << r.message;
  EXPECT_LE((r.x - Eigen::Vector3d(0.4, 0.4, 0.2)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE((r.lambda_eq - Eigen::Vector2d(-1.6, 0.2)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(r.lambda_in[0], 0.0, 1e-9);
  EXPECT_NEAR(r.objective, 1.3, 1e-9);
  // An active inequality: x3 ≥ 0.3 (as −x3 ≤ −0.3 through C) moves the solution.
  q.C << 0, 0, 1;
  q.l_in << 0.3;
  q.u_in << kQpInfinity;
  const QpResult r2 = s->solve(q);
  ASSERT_EQ(r2.status, QpStatus::kSolved) << r2.message;
  EXPECT_NEAR(r2.x[2], 0.3, 1e-9);
  EXPECT_LT(r2.lambda_in[0], 0.0);  // lower side active
  ASSERT_EQ(r2.active_set.in.size(), 1u);
  EXPECT_EQ(r2.active_set.in[0], QpBound::kLower);
  // Stationarity H x + g + A_eqᵀλ_eq + Cᵀλ_in + λ_x = 0.
  const Eigen::VectorXd st = q.H * r2.x + q.g + q.A_eq.transpose() * r2.lambda_eq +
                             q.C.transpose() * r2.lambda_in + r2.lambda_x;
  EXPECT_LE(st.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(IpoptQp, InfeasibleQp) {
  QpProblem q(2, 0, 2);
  q.H.setIdentity();
  q.C << 1, 1, 1, 1;
  q.l_in << 2, -kQpInfinity;
  q.u_in << kQpInfinity, 1;
  auto s = reg().create<QpSolver>("ipopt");
  EXPECT_EQ(s->solve(q).status, QpStatus::kInfeasible);
}

}  // namespace
}  // namespace romopt::optim::testing
