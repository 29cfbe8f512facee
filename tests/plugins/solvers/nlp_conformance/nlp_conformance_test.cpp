// NLP solver conformance suite: every nlp_solver plugin on the plugin path (or the one named by
// ROMOPT_CONFORMANCE_PLUGIN / --plugin=) solves the problems of nlp_test_problems.h that it
// claims (NlpSolver::supported_classes) and must match the published optima and multipliers.
//
//   ROMOPT_PLUGIN_PATH=/my/plugins ROMOPT_CONFORMANCE_PLUGIN=my_solver ./test_nlp_conformance
//   ./test_nlp_conformance --plugin=/path/romopt_nlp_solver_my.so --options='{"tol":1e-9}'
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "nlp_test_problems.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/plugin/registry.h"

namespace romopt::optim::testing {
namespace {

std::string g_plugin_arg, g_options_arg;
std::string g_load_error;  ///< a plugin file on the path that failed to load (its solvers are left out)

struct SolverConfig {
  std::string plugin;    ///< name or .so path
  nlohmann::json options = nlohmann::json::object();
  std::string label;     ///< for test names
  double tol_x = 1e-5;   ///< x* within
  double tol_lambda = 1e-4;
};

// gtest prints parameters with this (instead of a byte dump).
void PrintTo(const SolverConfig& c, std::ostream* os) { *os << c.label << " " << c.options.dump(); }

plugin::Registry& registry() {
  static plugin::Registry* r = [] {
    auto* reg = new plugin::Registry();
    try {
      reg->load_search_path(plugin::Registry::default_search_path());
    } catch (const InputError& e) {
      std::fprintf(stderr, "[conformance] some plugins failed to load (ignored here): %s\n",
                   e.what());
      g_load_error = e.what();
    }
    return reg;
  }();
  return *r;
}

std::string sanitize(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

void set_tolerances(SolverConfig& c, const std::string& name) {
  if (name == "ipopt") c.tol_x = 1e-6, c.tol_lambda = 1e-5;  // issue 4: Ipopt 1e-6 / 1e-5
  if (name == "sqp") c.tol_x = 1e-6, c.tol_lambda = 1e-5;    // the same for the dense SQP
}

/// Options the suite gives a known plugin when none are selected. Ipopt runs at tol = 1e-12:
/// at its default 1e-8 an interior point stops ~5e-5 from a weakly active bound (error ~ √μ),
/// which the degenerate problem's 1e-6 check would flag.
nlohmann::json default_options(const std::string& name) {
  if (name == "ipopt") return {{"tol", 1e-12}};
  return nlohmann::json::object();
}

std::vector<SolverConfig> configs() {
  std::vector<SolverConfig> out;
  std::string sel = g_plugin_arg;
  std::string opts = g_options_arg;
  if (sel.empty() && std::getenv("ROMOPT_CONFORMANCE_PLUGIN"))
    sel = std::getenv("ROMOPT_CONFORMANCE_PLUGIN");
  if (opts.empty() && std::getenv("ROMOPT_CONFORMANCE_OPTIONS"))
    opts = std::getenv("ROMOPT_CONFORMANCE_OPTIONS");
  if (!sel.empty()) {
    SolverConfig c;
    c.plugin = sel;
    if (!opts.empty()) c.options = nlohmann::json::parse(opts);
    std::string base = sel.substr(sel.find_last_of('/') + 1);
    c.label = sanitize(base);
    set_tolerances(c, sel);
    out.push_back(c);
    return out;
  }
  for (const auto& name : registry().names(NlpSolver::kKind)) {
    SolverConfig c;
    c.plugin = name;
    c.options = default_options(name);
    c.label = sanitize(name);
    set_tolerances(c, name);
    out.push_back(c);
    if (name == "nlopt") {  // the other algorithms of the nlopt plugin
      for (const char* alg : {"auglag", "mma", "ccsaq"}) {
        SolverConfig v = c;
        v.options = {{"algorithm", alg}};
        v.label = std::string("nlopt_") + alg;
        out.push_back(v);
      }
    }
  }
  return out;
}

std::shared_ptr<NlpSolver> make(const SolverConfig& c) {
  return registry().create<NlpSolver>(c.plugin, c.options, "conformance:" + c.label);
}

std::string vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  char buf[64];
  for (int i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.10g", i ? ", " : "", v[i]);
    s += buf;
  }
  return s + "]";
}

std::vector<std::string> problem_names(const std::vector<TestProblem>& v) {
  std::vector<std::string> out;
  for (const auto& p : v) out.push_back(p.name);
  return out;
}

using Param = std::tuple<SolverConfig, std::string>;
std::string param_name(const ::testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param).label + "__" + std::get<1>(info.param);
}

// -------------------------------------------------------------------------------------------

class NlpConformanceOptimal : public ::testing::TestWithParam<Param> {};

TEST_P(NlpConformanceOptimal, MatchesPublishedOptimumAndMultipliers) {
  const auto& [cfg, pname] = GetParam();
  const TestProblem& tp = problem(pname);
  auto solver = make(cfg);
  if (!solver->supports_all(tp.classes)) GTEST_SKIP() << solver->name() << " does not claim this problem's classes";
  TestNlp nlp(tp);
  const NlpResult r = solver->solve(nlp, NlpStart(tp.x0));
  SCOPED_TRACE(solver->name() + " on " + tp.name + ": " + to_json(r).dump());
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  ASSERT_EQ(r.x.size(), tp.n);
  ASSERT_EQ(r.g.size(), tp.m);
  ASSERT_EQ(r.lambda_g.size(), tp.m);
  ASSERT_EQ(r.lambda_x.size(), tp.n);
  EXPECT_LE((r.x - tp.x_star).cwiseAbs().maxCoeff(), cfg.tol_x)
      << "x = " << vec(r.x) << ", x* = " << vec(tp.x_star);
  EXPECT_NEAR(r.f, tp.f_star, cfg.tol_x * std::max(1.0, std::abs(tp.f_star)));
  if (tp.m > 0) {
    EXPECT_LE((r.lambda_g - tp.lambda_g_star).cwiseAbs().maxCoeff(), cfg.tol_lambda)
        << "lambda_g = " << vec(r.lambda_g) << ", expected " << vec(tp.lambda_g_star);
  }
  EXPECT_LE((r.lambda_x - tp.lambda_x_star).cwiseAbs().maxCoeff(), cfg.tol_lambda)
      << "lambda_x = " << vec(r.lambda_x) << ", expected " << vec(tp.lambda_x_star);
  EXPECT_LE(max_violation(NlpBounds(nlp), r.x, r.g), 1e-6);
  Eigen::VectorXd g(tp.m);
  ASSERT_TRUE(nlp.constraints(r.x, g));
  if (tp.m > 0) { EXPECT_LE((g - r.g).cwiseAbs().maxCoeff(), 1e-9) << "result.g is not g(result.x)"; }
  EXPECT_GE(r.wall_time, 0.0);
  EXPECT_TRUE(r.details.contains("solver"));
}

INSTANTIATE_TEST_SUITE_P(All, NlpConformanceOptimal,
                         ::testing::Combine(::testing::ValuesIn(configs()),
                                            ::testing::ValuesIn(problem_names(optimal_problems()))),
                         param_name);

// -------------------------------------------------------------------------------------------

class NlpConformanceFailure : public ::testing::TestWithParam<Param> {};

TEST_P(NlpConformanceFailure, ReportsStatus) {
  const auto& [cfg, pname] = GetParam();
  const TestProblem& tp = problem(pname);
  auto solver = make(cfg);
  if (!solver->supports_all(tp.classes)) GTEST_SKIP() << solver->name() << " does not claim this problem's classes";
  if (tp.expect == Expect::kInfeasible) {
    TestNlp nlp(tp);
    const NlpResult r = solver->solve(nlp, NlpStart(tp.x0));
    EXPECT_EQ(r.status, NlpStatus::kInfeasible) << to_string(r.status) << ": " << r.message;
    return;
  }
  for (int mode : {0, 1, 2}) {  // NaN, false, throw
    SCOPED_TRACE(std::string("failure mode ") + (mode == 0 ? "NaN" : mode == 1 ? "false" : "throw"));
    TestNlp nlp(tp, true, mode);
    NlpResult r;
    ASSERT_NO_THROW(r = solver->solve(nlp, NlpStart(tp.x0)));
    EXPECT_EQ(r.status, NlpStatus::kEvaluationError) << to_string(r.status) << ": " << r.message;
    EXPECT_EQ(r.failed_evaluation, tp.failing) << to_string(r.failed_evaluation);
    EXPECT_NE(r.message.find(to_string(tp.failing)), std::string::npos) << r.message;
  }
}

INSTANTIATE_TEST_SUITE_P(All, NlpConformanceFailure,
                         ::testing::Combine(::testing::ValuesIn(configs()),
                                            ::testing::ValuesIn(problem_names(failure_problems()))),
                         param_name);

// -------------------------------------------------------------------------------------------

class NlpConformanceSolver : public ::testing::TestWithParam<SolverConfig> {};

std::string config_name(const ::testing::TestParamInfo<SolverConfig>& info) {
  return info.param.label;
}

TEST_P(NlpConformanceSolver, WarmStartFromSolutionNeedsFewerIterations) {
  auto solver = make(GetParam());
  const TestProblem& tp = problem("hs071");
  if (!solver->supports_all({ProblemClass::kWarmStart, ProblemClass::kBounds,
                             ProblemClass::kEqualities, ProblemClass::kInequalities}))
    GTEST_SKIP();
  TestNlp nlp(tp);
  const NlpResult cold = solver->solve(nlp, NlpStart(tp.x0));
  ASSERT_TRUE(cold.ok()) << cold.message;
  const NlpResult warm = solver->solve(nlp, NlpStart::from(cold));
  ASSERT_TRUE(warm.ok()) << warm.message;
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_LE((warm.x - tp.x_star).cwiseAbs().maxCoeff(), GetParam().tol_x);
  EXPECT_LE((warm.lambda_g - tp.lambda_g_star).cwiseAbs().maxCoeff(), GetParam().tol_lambda);
}

TEST_P(NlpConformanceSolver, WithoutHessianStillSolves) {
  auto solver = make(GetParam());
  for (const char* pn : {"hs071", "hs035", "hs040"}) {
    const TestProblem& tp = problem(pn);
    if (!solver->supports_all(tp.classes)) continue;
    SCOPED_TRACE(pn);
    TestNlp nlp(tp, /*hessian=*/false);
    const NlpResult r = solver->solve(nlp, NlpStart(tp.x0));
    ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
    // Quasi-Newton: looser than the exact-Hessian checks.
    EXPECT_LE((r.x - tp.x_star).cwiseAbs().maxCoeff(), 1e-5);
    if (tp.m > 0) { EXPECT_LE((r.lambda_g - tp.lambda_g_star).cwiseAbs().maxCoeff(), 1e-4); }
  }
}

TEST_P(NlpConformanceSolver, CallbackCanStop) {
  auto solver = make(GetParam());
  const TestProblem& tp = problem("hs071");
  if (!solver->supports_all(tp.classes)) GTEST_SKIP();
  TestNlp nlp(tp);
  nlp.stop_after(2);
  const NlpResult r = solver->solve(nlp, NlpStart(tp.x0));
  EXPECT_EQ(r.status, NlpStatus::kUserStop) << to_string(r.status) << ": " << r.message;
  EXPECT_EQ(nlp.callbacks(), 3);
}

// A budget given with the start (NlpStart::time_limit: a real-time caller's time left) stops a
// slow solve as the solver's own time_limit option does; with both, the smaller holds.
TEST_P(NlpConformanceSolver, TheStartsTimeLimitStopsASlowSolve) {
  const TestProblem& tp = problem("hs071");
  struct Slow : TestNlp {
    using TestNlp::TestNlp;
    bool on_iteration(const NlpIteration& it) const override {
      const auto t = std::chrono::steady_clock::now();
      while (std::chrono::steady_clock::now() - t < std::chrono::milliseconds(20)) {
      }
      return TestNlp::on_iteration(it);
    }
  };
  SolverConfig c = GetParam();
  for (const double option : {0.0, 10.0}) {
    SCOPED_TRACE(option);
    c.options["time_limit"] = option;
    auto solver = make(c);
    if (!solver->supports_all(tp.classes)) GTEST_SKIP();
    Slow nlp(tp);
    NlpStart start(tp.x0);
    start.time_limit = 0.05;
    const NlpResult r = solver->solve(nlp, start);
    EXPECT_EQ(r.status, NlpStatus::kTimeLimit) << to_string(r.status) << ": " << r.message;
    EXPECT_LT(r.wall_time, 1.0);
    EXPECT_GE(nlp.callbacks(), 1);
  }
  // and without one the same solve runs to its end
  c.options["time_limit"] = 0.0;
  Slow nlp(tp);
  EXPECT_TRUE(make(c)->solve(nlp, NlpStart(tp.x0)).ok());
}

TEST_P(NlpConformanceSolver, MalformedProblemIsInvalid) {
  auto solver = make(GetParam());
  struct Bad : TestNlp {
    using TestNlp::TestNlp;
    SparsityPattern jacobian_structure() const override {
      SparsityPattern s = TestNlp::jacobian_structure();
      s.rows[0] = 7;  // out of range
      return s;
    }
  } nlp(problem("hs071"));
  const NlpResult r = solver->solve(nlp, NlpStart(problem("hs071").x0));
  EXPECT_EQ(r.status, NlpStatus::kInvalidProblem) << r.message;
  EXPECT_NE(r.message.find("Jacobian"), std::string::npos) << r.message;
}

TEST_P(NlpConformanceSolver, WrongStartSizeThrows) {
  auto solver = make(GetParam());
  TestNlp nlp(problem("hs071"));
  EXPECT_THROW(solver->solve(nlp, NlpStart(Eigen::VectorXd::Zero(3))), InputError);
}

TEST_P(NlpConformanceSolver, LargeSparseProblem) {
  auto solver = make(GetParam());
  if (!solver->supports_all({ProblemClass::kLarge, ProblemClass::kEqualities})) GTEST_SKIP();
  LuksanVlcek1 nlp(1000);
  const NlpResult r = solver->solve(nlp, NlpStart(nlp.x0()));
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_LE(r.g.cwiseAbs().maxCoeff(), 1e-7);
  // Stationarity with the returned multipliers.
  Eigen::VectorXd grad(1000), jv(nlp.jacobian_structure().nnz());
  ASSERT_TRUE(nlp.gradient(r.x, grad));
  ASSERT_TRUE(nlp.jacobian(r.x, jv));
  const auto s = nlp.jacobian_structure();
  for (int k = 0; k < s.nnz(); ++k) grad[s.cols[k]] += jv[k] * r.lambda_g[s.rows[k]];
  EXPECT_LE((grad + r.lambda_x).cwiseAbs().maxCoeff(), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(All, NlpConformanceSolver, ::testing::ValuesIn(configs()), config_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(NlpConformanceOptimal);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(NlpConformanceFailure);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(NlpConformanceSolver);

TEST(NlpConformanceSetup, AtLeastOneSolverFound) { EXPECT_FALSE(configs().empty()); }

// The project's own solvers are all covered: a plugin that is not built or does not load would
// otherwise just drop its cases. With ROMOPT_REQUIRE_ALL (CI) no plugin on the path may fail to load.
TEST(NlpConformanceSetup, TheShippedSolversAreCovered) {
  if (!g_plugin_arg.empty() || std::getenv("ROMOPT_CONFORMANCE_PLUGIN"))
    GTEST_SKIP() << "one plugin selected";  // not about anything missing
  const auto names = registry().names(NlpSolver::kKind);
  for (const char* n : {"ipopt", "nlopt", "sqp"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << "nlp_solver " << n << " is not on the plugin path";
  if (ROMOPT_REQUIRE_ALL) {
    EXPECT_EQ(g_load_error, "") << "a plugin failed to load";
  }
}

}  // namespace
}  // namespace romopt::optim::testing

// Own main (instead of gtest_main) to accept --plugin= and --options=.
int main(int argc, char** argv) {
  // Before InitGoogleTest: the parameterized tests are instantiated there.
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--plugin=", 9) == 0) romopt::optim::testing::g_plugin_arg = argv[i] + 9;
    if (std::strncmp(argv[i], "--options=", 10) == 0) romopt::optim::testing::g_options_arg = argv[i] + 10;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
