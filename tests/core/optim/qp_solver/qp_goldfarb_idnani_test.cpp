// Goldfarb–Idnani dense QP solver (core class): KKT conditions on random QPs, agreement with
// independent references (brute-force active-set enumeration, KKT solve of the final active set),
// warm start, infeasibility, invalid input, iteration limit, factorization reuse.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>

#include "qp_test_problems.h"
#include "romopt/optim/qp_goldfarb_idnani.h"
#include "romopt/optim/qp_kkt.h"

namespace romopt::optim {
namespace {

using testing::RandomQpSpec;
using testing::random_qp;

constexpr double kTol = 1e-8;

void expect_kkt(const QpProblem& p, const QpResult& r, double tol = kTol) {
  ASSERT_EQ(r.status, QpStatus::kSolved) << r.message;
  const QpKktErrors e = qp_kkt_errors(p, r);
  EXPECT_LE(e.stationarity, tol);
  EXPECT_LE(e.primal, tol);
  EXPECT_LE(e.dual_sign, tol);
  EXPECT_LE(e.complementarity, tol);
  EXPECT_NEAR(r.objective, p.objective(r.x), 1e-9 * (1 + std::abs(r.objective)));
}

// The active set reported must match the multipliers' signs and the tight constraints.
void expect_active_set_consistent(const QpProblem& p, const QpResult& r) {
  const Eigen::VectorXd cx = p.C * r.x;
  for (int i = 0; i < p.num_inequalities(); ++i) {
    const QpBound b = r.active_set.in[i];
    if (b == QpBound::kLower) { EXPECT_NEAR(cx[i], p.l_in[i], 1e-9); }
    if (b == QpBound::kUpper) { EXPECT_NEAR(cx[i], p.u_in[i], 1e-9); }
    if (b == QpBound::kInactive) { EXPECT_EQ(r.lambda_in[i], 0.0); }
    if (b == QpBound::kLower) { EXPECT_LE(r.lambda_in[i], 1e-12); }
    if (b == QpBound::kUpper) { EXPECT_GE(r.lambda_in[i], -1e-12); }
  }
  for (int j = 0; j < static_cast<int>(r.active_set.x.size()); ++j) {
    const QpBound b = r.active_set.x[j];
    if (b == QpBound::kLower) { EXPECT_NEAR(r.x[j], p.lx[j], 1e-9); }
    if (b == QpBound::kUpper) { EXPECT_NEAR(r.x[j], p.ux[j], 1e-9); }
    if (b == QpBound::kInactive) { EXPECT_EQ(r.lambda_x[j], 0.0); }
  }
}

struct SizeCase {
  int n, m_eq, m_in;
  bool bounds;
};

class RandomQp : public ::testing::TestWithParam<SizeCase> {};

TEST_P(RandomQp, KktAndFinalActiveSetReference) {
  const SizeCase sc = GetParam();
  GoldfarbIdnaniQp solver;
  int total_active = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    RandomQpSpec spec{sc.n, sc.m_eq, sc.m_in, sc.bounds, seed};
    spec.equal_rows = seed % 4 == 0 ? 0.1 : 0.0;
    const QpProblem p = random_qp(spec);
    const QpResult r = solver.solve(p);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_kkt(p, r);
    expect_active_set_consistent(p, r);
    total_active += r.active_set.size();
    // Independent reference: KKT system of the final active set, by full-pivot LU.
    const testing::Reference ref = testing::solve_with_active_set(p, r.active_set);
    ASSERT_TRUE(ref.ok);
    EXPECT_LE((ref.x - r.x).lpNorm<Eigen::Infinity>(), kTol);
    if (!ref.unique_multipliers) continue;  // dependent active rows (e.g. l == u rows)
    if (sc.m_eq) {
      EXPECT_LE((ref.lambda_eq - r.lambda_eq).lpNorm<Eigen::Infinity>(), kTol);
    }
    if (sc.m_in) {
      EXPECT_LE((ref.lambda_in - r.lambda_in).lpNorm<Eigen::Infinity>(), kTol);
    }
    EXPECT_LE((ref.lambda_x - r.lambda_x).lpNorm<Eigen::Infinity>(), kTol);
  }
  if (sc.m_in + (sc.bounds ? sc.n : 0) > 0) {
    EXPECT_GT(total_active, 0) << "test problems too easy";
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, RandomQp,
                         ::testing::Values(SizeCase{1, 0, 0, true}, SizeCase{2, 0, 3, false},
                                           SizeCase{3, 1, 2, true}, SizeCase{5, 2, 6, true},
                                           SizeCase{10, 3, 12, true}, SizeCase{20, 5, 20, true},
                                           SizeCase{30, 10, 30, true}, SizeCase{40, 0, 60, false},
                                           SizeCase{60, 20, 40, true}, SizeCase{60, 59, 10, true}),
                         [](const auto& info) {
                           const SizeCase& s = info.param;
                           std::ostringstream os;  // (operator+ trips GCC 12's -Wrestrict)
                           os << "n" << s.n << "_eq" << s.m_eq << "_in" << s.m_in
                              << (s.bounds ? "_b" : "");
                           return os.str();
                         });

// Brute force: every combination of active sides; the unique KKT point of a strictly convex QP.
testing::Reference brute_force(const QpProblem& p) {
  const int m_in = p.num_inequalities(), n = p.num_variables();
  const bool bounds = p.has_bounds();
  const int k = m_in + (bounds ? n : 0);
  QpActiveSet as;
  as.in.assign(m_in, QpBound::kInactive);
  as.x.assign(bounds ? n : 0, QpBound::kInactive);
  testing::Reference found;
  int count = 0;
  std::function<void(int)> rec = [&](int i) {
    if (i == k) {
      testing::Reference ref = testing::solve_with_active_set(p, as);
      if (!ref.ok || !ref.unique_multipliers) return;
      if (qp_kkt_errors(p, ref.x, ref.lambda_eq, ref.lambda_in, ref.lambda_x).max() > 1e-9) return;
      ++count;
      found = ref;
      return;
    }
    QpBound& b = i < m_in ? as.in[i] : as.x[i - m_in];
    const double lo = i < m_in ? p.l_in[i] : p.lx[i - m_in];
    const double up = i < m_in ? p.u_in[i] : p.ux[i - m_in];
    b = QpBound::kInactive;
    rec(i + 1);
    if (std::isfinite(lo)) { b = QpBound::kLower; rec(i + 1); }
    if (std::isfinite(up) && up != lo) { b = QpBound::kUpper; rec(i + 1); }
    b = QpBound::kInactive;
  };
  rec(0);
  EXPECT_GE(count, 1);
  return found;
}

TEST(GoldfarbIdnani, AgreesWithBruteForceEnumerationOnTinyQps) {
  GoldfarbIdnaniQp solver;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    RandomQpSpec spec{3, seed % 3 == 0 ? 1 : 0, 3, true, seed};
    spec.pull = 5.0;
    const QpProblem p = random_qp(spec);
    const QpResult r = solver.solve(p);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_kkt(p, r);
    const testing::Reference ref = brute_force(p);
    EXPECT_LE((ref.x - r.x).lpNorm<Eigen::Infinity>(), kTol);
    EXPECT_LE((ref.lambda_in - r.lambda_in).lpNorm<Eigen::Infinity>(), kTol);
    EXPECT_LE((ref.lambda_x - r.lambda_x).lpNorm<Eigen::Infinity>(), kTol);
  }
}

TEST(GoldfarbIdnani, KnownSolutionAndSignConvention) {
  // min ½(x0² + x1²) − x0 − x1  s.t.  x0 + x1 ≤ 1 (row), x1 ≥ 0.8 (bound), x0 − x1 = −0.6.
  // Solution x = (0.2, 0.8): the row is at its upper side (λ_in > 0); the bound is inactive.
  QpProblem p(2, 1, 1);
  p.H.setIdentity();
  p.g << -1, -1;
  p.A_eq << 1, -1;
  p.b_eq << -0.6;
  p.C << 1, 1;
  p.u_in << 1;
  p.lx << -kQpInfinity, 0.8;
  GoldfarbIdnaniQp solver;
  QpResult r = solver.solve(p);
  expect_kkt(p, r, 1e-12);
  EXPECT_NEAR(r.x[0], 0.2, 1e-12);
  EXPECT_NEAR(r.x[1], 0.8, 1e-12);
  // Stationarity: x − 1 + λ_eq (1, −1) + λ_in (1, 1) = 0 → λ_in = 0.5, λ_eq = 0.3.
  EXPECT_NEAR(r.lambda_in[0], 0.5, 1e-12);
  EXPECT_NEAR(r.lambda_eq[0], 0.3, 1e-12);
  EXPECT_EQ(r.active_set.in[0], QpBound::kUpper);
  EXPECT_EQ(r.active_set.x[1], QpBound::kInactive);
  // Upper bound x1 ≤ 0.7 becomes active (λ_x[1] > 0), the row not: x = (0.1, 0.7).
  p.ux << kQpInfinity, 0.7;
  p.lx << -kQpInfinity, -kQpInfinity;
  r = solver.solve(p);
  expect_kkt(p, r, 1e-12);
  EXPECT_NEAR(r.x[1], 0.7, 1e-12);
  EXPECT_EQ(r.active_set.x[1], QpBound::kUpper);
  EXPECT_GT(r.lambda_x[1], 0.0);
  EXPECT_EQ(r.active_set.in[0], QpBound::kInactive);
  // g = (1, 1) pulls x down; x1 ≥ 0.9 is active at its lower side: x = (0.3, 0.9),
  // x0 + 1 + λ_eq = 0 → λ_eq = −1.3; x1 + 1 − λ_eq + λ_x = 0 → λ_x[1] = −3.2.
  p.g << 1, 1;
  p.u_in << 2;
  p.lx << -kQpInfinity, 0.9;
  p.ux << kQpInfinity, kQpInfinity;
  r = solver.solve(p);
  expect_kkt(p, r, 1e-12);
  EXPECT_NEAR(r.x[0], 0.3, 1e-12);
  EXPECT_NEAR(r.x[1], 0.9, 1e-12);
  EXPECT_EQ(r.active_set.x[1], QpBound::kLower);
  EXPECT_NEAR(r.lambda_x[1], -3.2, 1e-12);
  EXPECT_NEAR(r.lambda_eq[0], -1.3, 1e-12);
  EXPECT_EQ(r.lambda_in[0], 0.0);
  EXPECT_EQ(r.active_set.in[0], QpBound::kInactive);
}

TEST(GoldfarbIdnani, UnconstrainedAndEmptyProblems) {
  GoldfarbIdnaniQp solver;
  QpProblem p(3, 0, 0);
  p.H = Eigen::Vector3d(1, 2, 4).asDiagonal();
  p.g << 1, 1, 1;
  QpResult r = solver.solve(p);
  expect_kkt(p, r, 1e-14);
  EXPECT_NEAR(r.x[2], -0.25, 1e-15);
  EXPECT_EQ(r.iterations, 0);
  QpProblem empty(0, 0, 0);
  r = solver.solve(empty);
  EXPECT_EQ(r.status, QpStatus::kSolved);
  EXPECT_EQ(r.x.size(), 0);
}

// Param: whether the warm fast path (warm set tried as given) is enabled; without it every warm
// start goes through the general path (factorize the set into J, R; repair; dual iterations).
class WarmStart : public ::testing::TestWithParam<bool> {};

TEST_P(WarmStart, AfterSmallChangeNeedsFewerIterations) {
  GoldfarbIdnaniOptions o;
  o.warm_fast_path = GetParam();
  GoldfarbIdnaniQp solver(o);
  int cold_total = 0, warm_total = 0;
  for (unsigned seed = 1; seed <= 15; ++seed) {
    RandomQpSpec spec{30, 8, 25, true, seed};
    QpProblem p = random_qp(spec);
    const QpResult r0 = solver.solve(p);
    ASSERT_EQ(r0.status, QpStatus::kSolved);
    // Small change: gradient, a right-hand side and a row.
    p.g *= 1.01;
    p.b_eq.array() += 1e-3;
    p.C.row(0) *= 1.001;
    const QpResult cold = solver.solve(p);
    const QpWarmStart ws = QpWarmStart::from(r0);
    const QpResult warm = solver.solve(p, &ws);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_TRUE(solver.last_stats().warm_started);
    if (!GetParam()) {
      EXPECT_FALSE(solver.last_stats().warm_fast_path);
    }
    expect_kkt(p, warm);
    EXPECT_LE((warm.x - cold.x).lpNorm<Eigen::Infinity>(), kTol);
    EXPECT_LE((warm.lambda_in - cold.lambda_in).lpNorm<Eigen::Infinity>(), kTol);
    EXPECT_LT(warm.iterations, cold.iterations);
    cold_total += cold.iterations;
    warm_total += warm.iterations;
  }
  EXPECT_LT(warm_total * 3, cold_total) << "warm " << warm_total << " cold " << cold_total;
}

TEST_P(WarmStart, LargerChangesStillSolveAndAgreeWithCold) {
  GoldfarbIdnaniOptions o;
  o.warm_fast_path = GetParam();
  GoldfarbIdnaniQp solver(o);
  GoldfarbIdnaniQp cold_solver;
  int fast = 0, general = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    QpProblem p = random_qp({25, 6, 20, true, 300 + seed});
    QpResult r = solver.solve(p);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    QpWarmStart ws = QpWarmStart::from(r);
    // A sequence of growing changes: some keep the active set, some do not.
    for (int step = 1; step <= 6; ++step) {
      p.g += 0.05 * step * Eigen::VectorXd::Ones(p.g.size());
      p.b_eq *= 1.0 + 0.01 * step;
      p.u_in.array() -= 0.01 * step;
      const QpResult warm = solver.solve(p, &ws);
      fast += solver.last_stats().warm_fast_path;
      general += !solver.last_stats().warm_fast_path;
      const QpResult cold = cold_solver.solve(p);
      SCOPED_TRACE("seed " + std::to_string(seed) + " step " + std::to_string(step));
      ASSERT_EQ(cold.status, warm.status);
      if (!cold.ok()) break;
      expect_kkt(p, warm);
      EXPECT_LE((warm.x - cold.x).lpNorm<Eigen::Infinity>(), kTol);
      EXPECT_LE((warm.lambda_in - cold.lambda_in).lpNorm<Eigen::Infinity>(), kTol);
      EXPECT_LE((warm.lambda_eq - cold.lambda_eq).lpNorm<Eigen::Infinity>(), kTol);
      EXPECT_LE((warm.lambda_x - cold.lambda_x).lpNorm<Eigen::Infinity>(), kTol);
      ws.assign(warm);
    }
  }
  EXPECT_GT(general, 0);  // some changes alter the active set: the general path runs
  if (GetParam()) {
    EXPECT_GT(fast, 0);
  } else {
    EXPECT_EQ(fast, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(FastPath, WarmStart, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "fast_path" : "general"; });

TEST(GoldfarbIdnani, WarmStartFromWrongOrStaleSetStillSolves) {
  GoldfarbIdnaniQp solver;
  RandomQpSpec spec{20, 4, 20, true, 7};
  const QpProblem p = random_qp(spec);
  // Everything at its lower side (mostly wrong, linearly dependent with n + 20 > n rows).
  QpWarmStart ws;
  ws.active_set.in.assign(20, QpBound::kLower);
  ws.active_set.x.assign(20, QpBound::kUpper);
  QpResult r = solver.solve(p, &ws);
  expect_kkt(p, r);
  // A warm start of the wrong size is ignored (cold start).
  ws.active_set.in.assign(3, QpBound::kLower);
  r = solver.solve(p, &ws);
  expect_kkt(p, r);
  EXPECT_FALSE(solver.last_stats().warm_started);
  // Warm start from the exact solution: zero iterations.
  const QpWarmStart exact = QpWarmStart::from(r);
  const QpResult r2 = solver.solve(p, &exact);
  expect_kkt(p, r2);
  EXPECT_EQ(r2.iterations, 0);
  EXPECT_TRUE(solver.last_stats().warm_fast_path);
}

TEST(GoldfarbIdnani, InfeasibleProblemsAreReported) {
  GoldfarbIdnaniQp solver;
  // x0 + x1 ≥ 2 with both x ≤ 0.5.
  QpProblem p(2, 0, 1);
  p.H.setIdentity();
  p.C << 1, 1;
  p.l_in << 2;
  p.ux << 0.5, 0.5;
  QpResult r = solver.solve(p);
  EXPECT_EQ(r.status, QpStatus::kInfeasible);
  EXPECT_FALSE(r.message.empty());
  // Inconsistent equalities (parallel rows, different right-hand sides).
  QpProblem e(3, 2, 0);
  e.H.setIdentity();
  e.A_eq << 1, 2, 3, 2, 4, 6;
  e.b_eq << 1, 3;
  r = solver.solve(e);
  EXPECT_EQ(r.status, QpStatus::kInfeasible) << r.message;
  // Consistent but redundant equalities are fine.
  e.b_eq << 1, 2;
  r = solver.solve(e);
  expect_kkt(e, r, 1e-12);
  // l > u.
  QpProblem b(2, 0, 0);
  b.H.setIdentity();
  b.lx << 0, 1;
  b.ux << 1, 0;
  r = solver.solve(b);
  EXPECT_EQ(r.status, QpStatus::kInfeasible);
  // Random infeasible: a feasible random QP plus two contradicting copies of one row.
  for (unsigned seed = 1; seed <= 10; ++seed) {
    QpProblem q = random_qp({15, 3, 10, true, seed});
    q.C.row(1) = q.C.row(0);
    q.l_in[1] = -kQpInfinity;
    q.u_in[1] = q.l_in[0] - 0.1;
    if (!std::isfinite(q.l_in[0])) q.l_in[0] = 0.0, q.u_in[1] = -0.1;
    q.u_in[0] = kQpInfinity;
    r = solver.solve(q);
    EXPECT_EQ(r.status, QpStatus::kInfeasible) << "seed " << seed;
    // Warm-started from the feasible problem's active set: still infeasible.
    QpWarmStart ws;
    ws.active_set.in.assign(10, QpBound::kInactive);
    ws.active_set.in[0] = QpBound::kLower;
    r = solver.solve(q, &ws);
    EXPECT_EQ(r.status, QpStatus::kInfeasible) << "warm, seed " << seed;
  }
}

TEST(GoldfarbIdnani, InvalidProblems) {
  GoldfarbIdnaniQp solver;
  QpProblem p = random_qp({4, 1, 2, true, 3});
  QpProblem bad = p;
  bad.H(1, 2) = std::nan("");
  bad.H(2, 1) = std::nan("");
  QpResult r = solver.solve(bad);
  EXPECT_EQ(r.status, QpStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("NaN"), std::string::npos) << r.message;
  bad = p;
  bad.g[0] = std::nan("");
  EXPECT_EQ(solver.solve(bad).status, QpStatus::kInvalidProblem);
  bad = p;
  bad.C(0, 0) = kQpInfinity;
  EXPECT_EQ(solver.solve(bad).status, QpStatus::kInvalidProblem);
  bad = p;
  bad.H(0, 0) = -1.0;  // indefinite
  r = solver.solve(bad);
  EXPECT_EQ(r.status, QpStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("positive definite"), std::string::npos) << r.message;
  bad = p;
  bad.H.setZero();  // singular (an LP)
  EXPECT_EQ(solver.solve(bad).status, QpStatus::kInvalidProblem);
  bad = p;
  bad.C.resize(2, 3);  // wrong size
  r = solver.solve(bad);
  EXPECT_EQ(r.status, QpStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("C"), std::string::npos) << r.message;
  bad = p;
  bad.l_in[0] = kQpInfinity;
  EXPECT_EQ(solver.solve(bad).status, QpStatus::kInvalidProblem);
  bad = p;
  bad.lx.resize(0);  // only one of lx/ux given
  EXPECT_EQ(solver.solve(bad).status, QpStatus::kInvalidProblem);
  // The solver recovers: the valid problem still solves after the failures.
  expect_kkt(p, solver.solve(p));
}

TEST(GoldfarbIdnani, IterationLimit) {
  GoldfarbIdnaniOptions o;
  o.max_iterations = 2;
  GoldfarbIdnaniQp solver(o);
  const QpProblem p = random_qp({20, 0, 30, true, 5, 6.0});
  GoldfarbIdnaniQp reference;
  const QpResult full = reference.solve(p);
  ASSERT_GT(full.iterations, 2);
  const QpResult r = solver.solve(p);
  EXPECT_EQ(r.status, QpStatus::kIterationLimit);
  EXPECT_LE(r.iterations, 2);
}

TEST(GoldfarbIdnani, ReusesFactorizationWhileHUnchanged) {
  GoldfarbIdnaniQp solver;
  QpProblem p = random_qp({10, 2, 8, true, 11});
  QpResult r = solver.solve(p);
  EXPECT_FALSE(solver.last_stats().factorization_reused);
  p.g[0] += 0.1;
  r = solver.solve(p);
  EXPECT_TRUE(solver.last_stats().factorization_reused);
  expect_kkt(p, r);
  p.H(0, 0) += 0.5;
  r = solver.solve(p);
  EXPECT_FALSE(solver.last_stats().factorization_reused);
  expect_kkt(p, r);
  // Different size: workspace re-made, still right.
  const QpProblem p2 = random_qp({12, 1, 5, false, 12});
  expect_kkt(p2, solver.solve(p2));
  expect_kkt(p, solver.solve(p));
}

TEST(GoldfarbIdnani, DegenerateAndRedundantConstraints) {
  GoldfarbIdnaniQp solver;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    QpProblem p = random_qp({8, 2, 6, true, seed, 6.0});
    // Duplicate rows and a row that duplicates a bound; an equality row given twice.
    p.C.conservativeResize(9, Eigen::NoChange);
    p.l_in.conservativeResize(9);
    p.u_in.conservativeResize(9);
    p.C.row(6) = p.C.row(0);
    p.l_in[6] = p.l_in[0];
    p.u_in[6] = p.u_in[0];
    p.C.row(7) = 2.0 * p.C.row(1);
    p.l_in[7] = 2.0 * p.l_in[1];
    p.u_in[7] = 2.0 * p.u_in[1];
    p.C.row(8).setZero();
    p.C(8, 0) = 1.0;
    p.l_in[8] = p.lx[0];
    p.u_in[8] = p.ux[0];
    p.A_eq.conservativeResize(3, Eigen::NoChange);
    p.b_eq.conservativeResize(3);
    p.A_eq.row(2) = p.A_eq.row(0) - p.A_eq.row(1);
    p.b_eq[2] = p.b_eq[0] - p.b_eq[1];
    const QpResult r = solver.solve(p);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_kkt(p, r);
  }
}

}  // namespace
}  // namespace romopt::optim
