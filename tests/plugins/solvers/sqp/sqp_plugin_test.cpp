// sqp plugin specifics (the NLP conformance suite covers the interface): option validation,
// a primal-dual warm start from the solution takes 0 iterations, BFGS without a Hessian, and an
// inconsistent first linearization of a feasible problem is recovered by the elastic mode.
#include <gtest/gtest.h>

#include <cmath>

#include "nlp_test_problems.h"
#include "romopt/common/error.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/plugin/registry.h"

namespace romopt::optim::testing {
namespace {

plugin::Registry& reg() {
  static plugin::Registry* r = [] {
    auto* x = new plugin::Registry();
    x->load_file(std::string(ROMOPT_BUILD_PLUGIN_DIR) + "/romopt_nlp_solver_sqp.so");
    return x;
  }();
  return *r;
}

std::string error_of(const nlohmann::json& options) {
  try {
    reg().create<NlpSolver>("sqp", options, "exp.json:/solver");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SqpOptions, UnknownKeysTypesAndRangesAreRefused) {
  EXPECT_NE(error_of({{"max_itre", 10}}).find("max_itre"), std::string::npos);
  EXPECT_NE(error_of({{"tol", -1.0}}).find("tol"), std::string::npos);
  EXPECT_NE(error_of({{"constr_viol_tol", 0.0}}).find("constr_viol_tol"), std::string::npos);
  EXPECT_NE(error_of({{"max_iter", "many"}}).find("max_iter"), std::string::npos);
  EXPECT_NE(error_of({{"max_step", 0.0}}).find("max_step"), std::string::npos);
  EXPECT_EQ(error_of({{"tol", 1e-2}, {"constr_viol_tol", 1e-4}, {"print_level", 0}, {"max_iter", 100}}), "");
}

TEST(Sqp, WarmStartFromTheSolutionTakesNoIteration) {
  auto s = reg().create<NlpSolver>("sqp", nlohmann::json::object());
  const TestProblem& tp = problem("hs071");
  TestNlp nlp(tp);
  const NlpResult cold = s->solve(nlp, NlpStart(tp.x0));
  ASSERT_TRUE(cold.ok()) << cold.message;
  EXPECT_GT(cold.iterations, 2);
  const NlpResult warm = s->solve(nlp, NlpStart::from(cold));
  ASSERT_TRUE(warm.ok()) << warm.message;
  EXPECT_EQ(warm.iterations, 0);
  EXPECT_EQ(warm.details["hessian"], "exact");
}

TEST(Sqp, BfgsWithoutHessian) {
  auto s = reg().create<NlpSolver>("sqp", nlohmann::json::object());
  const TestProblem& tp = problem("hs071");
  TestNlp nlp(tp, /*hessian=*/false);
  const NlpResult r = s->solve(nlp, NlpStart(tp.x0));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.details["hessian"], "bfgs");
  EXPECT_LE((r.x - tp.x_star).cwiseAbs().maxCoeff(), 1e-6);
}

// min 0.1 (x − 2)² s.t. (x − 1)² ≥ 0.25, from x = 1: the row's gradient is 0 there, so the first
// QP's row 0·d ≥ 0.25 is inconsistent; the elastic mode moves off and the solve succeeds at the
// unconstrained minimum x = 2 (feasible, the row inactive). No Hessian: BFGS.
struct ZeroGradientRow : NlpProblem {
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 1; }
  void bounds(VectorRef xl, VectorRef xu, VectorRef gl, VectorRef gu) const override {
    xl[0] = -kNlpInfinity, xu[0] = kNlpInfinity, gl[0] = 0.25, gu[0] = kNlpInfinity;
  }
  bool objective(const ConstVectorRef& x, double& f) const override { f = 0.1 * (x[0] - 2.0) * (x[0] - 2.0); return true; }
  bool gradient(const ConstVectorRef& x, VectorRef g) const override { g[0] = 0.2 * (x[0] - 2.0); return true; }
  bool constraints(const ConstVectorRef& x, VectorRef g) const override { g[0] = (x[0] - 1.0) * (x[0] - 1.0); return true; }
  SparsityPattern jacobian_structure() const override { SparsityPattern p; p.add(0, 0); return p; }
  bool jacobian(const ConstVectorRef& x, VectorRef v) const override { v[0] = 2.0 * (x[0] - 1.0); return true; }
};

TEST(Sqp, ElasticModeRecoversFromAnInconsistentLinearization) {
  auto s = reg().create<NlpSolver>("sqp", nlohmann::json::object());
  ZeroGradientRow p;
  const NlpResult r = s->solve(p, NlpStart(Eigen::VectorXd::Constant(1, 1.0)));
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message << " " << r.details.dump();
  EXPECT_GE(r.details["elastic_iterations"].get<int>(), 1);
  EXPECT_NEAR(r.x[0], 2.0, 1e-6);  // the unconstrained minimum is feasible: (2 − 1)² ≥ 0.25
  EXPECT_NEAR(r.lambda_g[0], 0.0, 1e-8);
}

}  // namespace
}  // namespace romopt::optim::testing
