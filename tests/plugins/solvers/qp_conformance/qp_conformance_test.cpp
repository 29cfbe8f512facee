// Conformance suite for every plugin of kind `qp_solver` found by the plugin registry: random
// strictly convex QPs (equalities, two-sided rows, bounds; up to 60 variables) checked by their
// KKT conditions to 1e-8 and against independent references (the core Goldfarb–Idnani class and,
// for active-set solvers, a KKT solve of the reported active set); warm start; infeasible and
// invalid problems. And active_set_qp against an independent solver, Ipopt (the ipopt plugin's
// qp_solver), within a bound derived from Ipopt's stopping tolerances. To run it against a new solver, put its .so on ROMOPT_PLUGIN_PATH (or in the
// build tree's plugin folder) and run test_qp_conformance.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>

#include "qp_test_problems.h"
#include "romopt/common/error.h"
#include "romopt/optim/qp_goldfarb_idnani.h"
#include "romopt/optim/qp_kkt.h"
#include "romopt/plugin/registry.h"

namespace romopt::optim {
namespace {

using testing::RandomQpSpec;
using testing::random_qp;

constexpr double kTol = 1e-8;

// The registry the suite uses: the global one, or, when some unrelated plugin in the folder fails
// to load (it is being written by someone else), a private one with every loadable file.
plugin::Registry& registry() {
  static plugin::Registry* reg = [] {
    try {
      return &plugin::Registry::global();
    } catch (const InputError& e) {
      std::cerr << "[qp_conformance] Registry::global() failed (" << e.what()
                << "); loading plugin files one by one\n";
      auto* r = new plugin::Registry();
      for (const auto& folder : plugin::Registry::default_search_path()) {
        std::error_code ec;
        for (const auto& f : std::filesystem::directory_iterator(folder, ec)) {
          const std::string name = f.path().filename().string();
          if (name.rfind("romopt_", 0) != 0 || f.path().extension() != ".so") continue;
          try {
            r->load_file(f.path().string());
          } catch (const InputError& e2) {
            std::cerr << "[qp_conformance] skipping " << name << ": " << e2.what() << "\n";
          }
        }
      }
      return r;
    }
  }();
  return *reg;
}

std::vector<std::string> qp_plugins() { return registry().names(QpSolver::kKind); }

class QpConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { solver_ = registry().create<QpSolver>(GetParam()); }
  std::shared_ptr<QpSolver> solver_;
};

void expect_kkt(const QpProblem& p, const QpResult& r) {
  ASSERT_EQ(r.status, QpStatus::kSolved) << to_string(r.status) << ": " << r.message;
  const QpKktErrors e = qp_kkt_errors(p, r);
  EXPECT_LE(e.stationarity, kTol);
  EXPECT_LE(e.primal, kTol);
  EXPECT_LE(e.dual_sign, kTol);
  EXPECT_LE(e.complementarity, kTol);
  EXPECT_NEAR(r.objective, p.objective(r.x), 1e-8 * (1 + std::abs(r.objective)));
}

TEST(QpConformanceSetup, ActiveSetQpIsRegistered) {
  const auto names = qp_plugins();
  EXPECT_NE(std::find(names.begin(), names.end(), "active_set_qp"), names.end());
}

TEST_P(QpConformance, RandomQpsSatisfyKktAndAgreeWithReferences) {
  GoldfarbIdnaniQp reference;
  const bool active_set = solver_->traits().warm_start_reduces_iterations;
  struct Size { int n, m_eq, m_in; bool bounds; };
  for (const Size s : {Size{2, 0, 2, true}, Size{5, 1, 5, true}, Size{12, 4, 10, false},
                       Size{25, 8, 20, true}, Size{40, 10, 30, true}, Size{60, 20, 40, true}}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      RandomQpSpec spec{s.n, s.m_eq, s.m_in, s.bounds, 100 + seed};
      spec.equal_rows = seed == 4 ? 0.15 : 0.0;
      const QpProblem p = random_qp(spec);
      SCOPED_TRACE("n " + std::to_string(s.n) + " seed " + std::to_string(seed));
      const QpResult r = solver_->solve(p);
      expect_kkt(p, r);
      const QpResult ref = reference.solve(p);
      ASSERT_TRUE(ref.ok());
      EXPECT_LE((r.x - ref.x).lpNorm<Eigen::Infinity>(), kTol);
      if (s.m_eq) {
        EXPECT_LE((r.lambda_eq - ref.lambda_eq).lpNorm<Eigen::Infinity>(), kTol);
      }
      if (s.m_in) {
        EXPECT_LE((r.lambda_in - ref.lambda_in).lpNorm<Eigen::Infinity>(), kTol);
      }
      EXPECT_LE((r.lambda_x - ref.lambda_x).lpNorm<Eigen::Infinity>(), kTol);
      if (active_set) {
        const testing::Reference kkt = testing::solve_with_active_set(p, r.active_set);
        ASSERT_TRUE(kkt.ok);
        EXPECT_LE((r.x - kkt.x).lpNorm<Eigen::Infinity>(), kTol);
        if (kkt.unique_multipliers) {
          EXPECT_LE((r.lambda_x - kkt.lambda_x).lpNorm<Eigen::Infinity>(), kTol);
        }
      }
    }
  }
}

TEST_P(QpConformance, SolveIntoMatchesSolveAndIsRepeatable) {
  const QpProblem p = random_qp({15, 3, 12, true, 42});
  const QpResult a = solver_->solve(p);
  QpResult b;
  solver_->solve_into(p, nullptr, b);
  solver_->solve_into(p, nullptr, b);
  ASSERT_EQ(a.status, QpStatus::kSolved);
  EXPECT_EQ(b.status, QpStatus::kSolved);
  EXPECT_LE((a.x - b.x).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_EQ(a.active_set.in, b.active_set.in);
  EXPECT_EQ(a.active_set.x, b.active_set.x);
}

TEST_P(QpConformance, WarmStartAfterSmallChange) {
  int cold_total = 0, warm_total = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    QpProblem p = random_qp({30, 8, 25, true, 200 + seed});
    const QpResult r0 = solver_->solve(p);
    ASSERT_EQ(r0.status, QpStatus::kSolved) << r0.message;
    p.g *= 1.01;
    p.b_eq.array() += 1e-3;
    const QpResult cold = solver_->solve(p);
    const QpWarmStart ws = QpWarmStart::from(r0);
    const QpResult warm = solver_->solve(p, &ws);
    expect_kkt(p, warm);
    EXPECT_LE((warm.x - cold.x).lpNorm<Eigen::Infinity>(), kTol);
    cold_total += cold.iterations;
    warm_total += warm.iterations;
    if (solver_->traits().warm_start_reduces_iterations) {
      EXPECT_LT(warm.iterations, cold.iterations) << "seed " << seed;
    }
  }
  if (solver_->traits().warm_start_reduces_iterations) {
    EXPECT_LT(warm_total, cold_total);
  }
}

TEST_P(QpConformance, InfeasibleQpIsReported) {
  QpProblem p(3, 1, 1);
  p.H.setIdentity();
  p.A_eq << 1, 1, 1;
  p.b_eq << 3;  // needs sum 3 ...
  p.C << 1, 1, 0;
  p.u_in << 0;  // ... with x0 + x1 ≤ 0 and x2 ≤ 1
  p.ux << kQpInfinity, kQpInfinity, 1.0;
  const QpResult r = solver_->solve(p);
  EXPECT_EQ(r.status, QpStatus::kInfeasible) << to_string(r.status) << ": " << r.message;
  // Infeasible after a change of rows: a feasible random QP plus a contradicting copy of a row.
  QpProblem c = random_qp({20, 5, 15, true, 9});
  c.C.row(1) = c.C.row(0);
  c.l_in[0] = std::isfinite(c.l_in[0]) ? c.l_in[0] : 0.0;
  c.u_in[0] = kQpInfinity;
  c.l_in[1] = -kQpInfinity;
  c.u_in[1] = c.l_in[0] - 0.1;
  const QpResult rc = solver_->solve(c);
  EXPECT_EQ(rc.status, QpStatus::kInfeasible) << to_string(rc.status) << ": " << rc.message;
  // Crossed bounds (lx > ux): infeasible, or refused as invalid (qp_solver.h allows both).
  QpProblem q = random_qp({20, 5, 15, true, 9});
  q.lx[3] = q.ux[3] + 1.0;
  const QpResult rq = solver_->solve(q);
  EXPECT_TRUE(rq.status == QpStatus::kInfeasible || rq.status == QpStatus::kInvalidProblem)
      << to_string(rq.status);
  EXPECT_FALSE(rq.message.empty());
}

TEST_P(QpConformance, NanInputIsInvalidProblem) {
  QpProblem p = random_qp({6, 1, 4, true, 3});
  QpProblem bad = p;
  bad.H(0, 1) = bad.H(1, 0) = std::nan("");
  QpResult r = solver_->solve(bad);
  EXPECT_EQ(r.status, QpStatus::kInvalidProblem) << to_string(r.status);
  EXPECT_FALSE(r.message.empty());
  bad = p;
  bad.g[2] = std::nan("");
  EXPECT_EQ(solver_->solve(bad).status, QpStatus::kInvalidProblem);
  bad = p;
  bad.C.resize(4, 5);
  EXPECT_EQ(solver_->solve(bad).status, QpStatus::kInvalidProblem);
  if (solver_->traits().requires_positive_definite) {
    bad = p;
    bad.H = -bad.H;
    EXPECT_EQ(solver_->solve(bad).status, QpStatus::kInvalidProblem);
  }
  expect_kkt(p, solver_->solve(p));  // still works afterwards
}

// active_set_qp against a solver that shares neither its algorithm nor its active set: Ipopt's
// interior-point method, through the ipopt plugin's qp_solver (the QP as an NLP). The references
// above are the core Goldfarb–Idnani class (active_set_qp's own algorithm) and a KKT solve of the
// active set active_set_qp reports. The ipopt qp_solver must be loaded: without it the test fails.
//
// The tolerance, from Ipopt's stopping test. Ipopt stops with "solved" only where, unscaled, its
// dual infeasibility, constraint violation and complementarity are each ≤ kIpoptTol (set below;
// acceptable-point stops are off, so "solved" means that level). Take the active set A of
// active_set_qp's solution x* and its KKT system K [x; λ_A] = rhs (qp_test_problems.h). Ipopt's
// point (x̃, λ̃) solves it up to a residual r̃: in the stationarity rows, the dual infeasibility
// plus the multipliers Ipopt leaves on inactive rows and bounds (each ≤ kIpoptTol / its slack);
// in the active rows, the constraint violation plus the distance Ipopt stays off an active side
// (≤ kIpoptTol / its multiplier). So ‖x̃ − x*‖₂ ≤ ‖K⁻¹‖₂ (‖r̃‖₂ + ‖r*‖₂), r* active_set_qp's own
// residual in K. Slacks and multipliers are those of x*, halved: Ipopt's are within the bound of
// them, which is checked to be below half of the smallest. The objective then differs by at most
// ‖∇f(x*)‖₂ d + ½ ‖H‖₂ d², d that bound, plus the rounding of evaluating it.
constexpr double kIpoptTol = 1e-12;

TEST(QpIndependentCheck, ActiveSetQpAgreesWithIpoptOnRandomConvexQps) {
  ASSERT_TRUE(registry().has(QpSolver::kKind, "ipopt"))
      << "the ipopt plugin's qp_solver is not loaded (build romopt_plugin_ipopt)";
  ASSERT_TRUE(registry().has(QpSolver::kKind, "active_set_qp"));
  EXPECT_NE(registry().descriptor(QpSolver::kKind, "ipopt").description.find("Ipopt"), std::string::npos);
  const auto active_set = registry().create<QpSolver>("active_set_qp");
  const auto ipopt = registry().create<QpSolver>(
      "ipopt", {{"tol", kIpoptTol}, {"dual_inf_tol", kIpoptTol}, {"constr_viol_tol", kIpoptTol},
                {"compl_inf_tol", kIpoptTol}, {"acceptable_iter", 0}});
  struct Size { int n, m_eq, m_in; };
  const double eps = std::numeric_limits<double>::epsilon();
  double worst_ratio = 0.0;
  for (const Size s : {Size{4, 1, 4}, Size{10, 3, 8}, Size{20, 5, 15}, Size{40, 10, 30}}) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      RandomQpSpec spec{s.n, s.m_eq, s.m_in, true, 300 + seed};
      spec.equal_rows = seed == 5 ? 0.15 : 0.0;
      const QpProblem p = random_qp(spec);
      SCOPED_TRACE("n " + std::to_string(s.n) + " seed " + std::to_string(seed));
      const QpResult a = active_set->solve(p);
      ASSERT_EQ(a.status, QpStatus::kSolved) << a.message;
      const QpResult b = ipopt->solve(p);
      ASSERT_EQ(b.status, QpStatus::kSolved) << b.message;

      const int n = s.n;
      const testing::ActiveSetKkt kkt = testing::active_set_kkt(p, a.active_set);
      const int m = static_cast<int>(kkt.rows.size());
      // the residual bound of Ipopt's point: inactive rows and bounds (slack s: multiplier ≤ tol/s)
      const Eigen::VectorXd cx = p.C * a.x;
      double stationarity = kIpoptTol, smallest_slack = kQpInfinity;
      for (int i = 0; i < s.m_in; ++i) {
        if (!a.active_set.in.empty() && a.active_set.in[i] != QpBound::kInactive) continue;
        const double slack = std::min(cx[i] - p.l_in[i], p.u_in[i] - cx[i]);
        smallest_slack = std::min(smallest_slack, slack);
        stationarity += p.C.row(i).lpNorm<Eigen::Infinity>() * 2 * kIpoptTol / slack;
      }
      double bound_slack = kQpInfinity;
      for (int j = 0; j < n; ++j)
        if (a.active_set.x.empty() || a.active_set.x[j] == QpBound::kInactive)
          bound_slack = std::min(bound_slack, std::min(a.x[j] - p.lx[j], p.ux[j] - a.x[j]));
      smallest_slack = std::min(smallest_slack, bound_slack);
      stationarity += 2 * kIpoptTol / bound_slack;
      // active rows and bounds (multiplier λ: Ipopt stays ≤ tol/λ off the side); equalities: tol
      double active_sq = 0.0, smallest_multiplier = kQpInfinity;
      Eigen::VectorXd z(n + m);
      z.head(n) = a.x;
      for (int k = 0; k < m; ++k) {
        const testing::ActiveRow& r = kkt.rows[k];
        const bool equality = r.type == 0 || (r.type == 1 && p.l_in[r.index] == p.u_in[r.index]);
        const double lambda = r.type == 0 ? a.lambda_eq[r.index] : r.type == 1 ? a.lambda_in[r.index] : a.lambda_x[r.index];
        z[n + k] = lambda;
        double e = kIpoptTol;
        if (!equality) {
          smallest_multiplier = std::min(smallest_multiplier, std::abs(lambda));
          e += 2 * kIpoptTol / std::abs(lambda);
        }
        active_sq += e * e;
      }
      const double r_ipopt = std::sqrt(n * stationarity * stationarity + active_sq);
      const double r_active_set = (kkt.K * z - kkt.rhs).norm();
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(kkt.K);
      const double inv_norm = 1.0 / svd.singularValues()(n + m - 1);
      const double d = inv_norm * (r_ipopt + r_active_set);
      // the derivation holds where Ipopt's slacks and multipliers are within half of x*'s
      const double row_norm = std::max(1.0, p.C.rowwise().norm().maxCoeff());  // bounds: 1
      ASSERT_LT(d, 0.5 * std::min(smallest_multiplier, smallest_slack / row_norm))
          << "a near-degenerate QP (smallest multiplier " << smallest_multiplier << ", slack " << smallest_slack
          << "): choose other seeds";

      const double dx = (b.x - a.x).norm();
      EXPECT_LE(dx, d) << "bound from kIpoptTol " << d;
      worst_ratio = std::max(worst_ratio, dx / d);
      const Eigen::VectorXd grad = p.H * a.x + p.g;
      // the forward error of evaluating ½ xᵀHx + gᵀx in double, for either point
      const double rounding =
          16 * n * eps * (0.5 * a.x.cwiseAbs().dot(p.H.cwiseAbs() * a.x.cwiseAbs()) + p.g.cwiseAbs().dot(a.x.cwiseAbs()));
      const double df = grad.norm() * d + 0.5 * p.H.norm() * d * d + rounding;  // Frobenius ≥ ‖H‖₂
      EXPECT_LE(std::abs(p.objective(b.x) - p.objective(a.x)), df);
      EXPECT_LE(std::abs(b.objective - a.objective), df + rounding);
    }
  }
  std::cout << "[qp_conformance] active_set_qp vs ipopt: largest |x difference| / bound " << worst_ratio << "\n";
}

INSTANTIATE_TEST_SUITE_P(Plugins, QpConformance, ::testing::ValuesIn(qp_plugins()),
                         [](const auto& info) { return info.param; });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(QpConformance);

}  // namespace
}  // namespace romopt::optim
