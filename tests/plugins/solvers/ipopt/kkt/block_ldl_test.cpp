// The block LDLᵀ of Ipopt's KKT systems (plugins/solvers/ipopt/kkt/block_ldl.h) against dense
// Eigen: the solve (with refinement) and the inertia on random saddle-point matrices of the form
// [H + Σ, Jᵀ; J, −δ], with H indefinite and duplicated triplets; both pairing rules on a
// Cassie-like warm-start matrix (warm_start_kkt.h); and the largest-entry analysis pinned.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "block_ldl.h"
#include "block_ldl_layout.h"
#include "warm_start_kkt.h"

namespace kkt = romopt::plugins::ipopt::kkt;

namespace {

struct Kkt {
  int n = 0;
  std::vector<int> irn, icn;  // 1-based, lower triangle, with duplicates
  std::vector<double> a;
  std::vector<char> is_dual;
  Eigen::MatrixXd dense;

  explicit Kkt(int size) : n(size), is_dual(size, 0), dense(Eigen::MatrixXd::Zero(size, size)) {}
  // One triplet (i, j, v), 0-based, either triangle: stored in the lower one and added to `dense`.
  void add(int i, int j, double v) {
    if (i < j) std::swap(i, j);
    irn.push_back(i + 1), icn.push_back(j + 1), a.push_back(v);
    dense(i, j) += v;
    if (i != j) dense(j, i) += v;
  }
};

Kkt random_kkt(int primal, int dual, unsigned seed, double dual_diagonal) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::bernoulli_distribution sparse(0.15);
  Kkt k(primal + dual);
  auto add = [&k](int i, int j, double v) { k.add(i, j, v); };
  for (int i = 0; i < primal; ++i) {
    add(i, i, 2.0 + u(rng));  // Σ-like diagonal, split into two triplets
    add(i, i, 0.5 * u(rng));
    for (int j = 0; j < i; ++j)
      if (sparse(rng)) add(i, j, 0.8 * u(rng));  // indefinite off-diagonal Hessian entries
  }
  for (int d = 0; d < dual; ++d) {
    const int row = primal + d;
    k.is_dual[row] = 1;
    add(row, row, -dual_diagonal);
    add(row, d % primal, 1.0 + std::abs(u(rng)));  // J full rank: a distinct strong entry per row
    for (int j = 0; j < primal; ++j)
      if (sparse(rng)) add(row, j, u(rng));
  }
  return k;
}

// A trajectory-like KKT matrix: `stages` stages of `primal` variables and `dual` constraints, each
// constraint on its own stage and the next (dynamics-like), the Hessian coupling neighbouring
// stages; and one constraint on the first and last stages (periodicity-like). Its elimination
// tree has long chains: wide relaxed supernodes, each updated by several others.
Kkt banded_kkt(int stages, int primal, int dual, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::bernoulli_distribution keep(0.5);
  const int np = stages * primal, nd = stages * dual + 1;
  Kkt k(np + nd);
  auto add = [&k](int i, int j, double v) { k.add(i, j, v); };
  for (int i = 0; i < np; ++i) {
    add(i, i, 1.0 + u(rng));
    for (int j = std::max(0, i - primal); j < i; ++j)
      if (keep(rng)) add(i, j, 0.6 * u(rng));
  }
  for (int d = 0; d < nd; ++d) {
    const int row = np + d;
    k.is_dual[row] = 1;
    const int stage = d == nd - 1 ? 0 : d / dual;
    add(row, stage * primal + d % dual, 1.5 + std::abs(u(rng)));
    for (int j = stage * primal; j < std::min(np, (stage + 2) * primal); ++j)
      if (keep(rng)) add(row, j, u(rng));
    if (d == nd - 1)
      for (int j = np - primal; j < np; ++j) add(row, j, u(rng));
  }
  return k;
}

int dense_negative(const Eigen::MatrixXd& m) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues();
  return static_cast<int>((ev.array() < 0).count());
}

}  // namespace

TEST(BlockLdl, SolvesAndCountsTheInertiaOfRandomSaddlePointSystems) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const int primal = 30 + static_cast<int>(seed), dual = 12 + static_cast<int>(seed % 5);
    const Kkt k = random_kkt(primal, dual, seed, seed % 2 ? 0.0 : 1e-6);
    const int nz = static_cast<int>(k.a.size());
    std::vector<int> sym = kkt::analyze(k.n, nz, k.irn.data(), k.icn.data(), k.a.data(), k.is_dual);
    ASSERT_TRUE(kkt::matches(sym.data(), k.n, nz, k.irn.data(), k.icn.data()));
    std::vector<double> f(kkt::factor_size(sym.data())), work(kkt::solve_workspace(sym.data()));
    const kkt::FactorInfo info = kkt::factor(sym.data(), k.a.data(), f.data(), 1e-12, 1e-8);
    EXPECT_EQ(info.negative, dense_negative(k.dense)) << "seed " << seed;
    std::mt19937 rng(seed + 100);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd b(k.n);
    for (int i = 0; i < k.n; ++i) b(i) = u(rng);
    const Eigen::VectorXd exact = k.dense.fullPivLu().solve(b);
    Eigen::VectorXd x = b;
    kkt::solve(sym.data(), f.data(), x.data(), work.data(), 2);
    EXPECT_LT((x - exact).lpNorm<Eigen::Infinity>(), 1e-9 * (1 + exact.lpNorm<Eigen::Infinity>())) << "seed " << seed;
    std::vector<double> r(k.n);
    EXPECT_LT(kkt::residual_ratio(sym.data(), f.data(), b.data(), x.data(), r.data()), 1e-13) << "seed " << seed;
  }
}

TEST(BlockLdl, NewValuesOnTheSamePatternRefactor) {
  Kkt k = random_kkt(40, 15, 7, 0.0);
  const int nz = static_cast<int>(k.a.size());
  std::vector<int> sym = kkt::analyze(k.n, nz, k.irn.data(), k.icn.data(), k.a.data(), k.is_dual);
  std::vector<double> f(kkt::factor_size(sym.data())), work(kkt::solve_workspace(sym.data()));
  // Scale the primal diagonal up and the Hessian's off-diagonal down: a different inertia-correct matrix.
  for (int e = 0; e < nz; ++e) {
    const int i = k.irn[e] - 1, j = k.icn[e] - 1;
    const double old = k.a[e];
    k.a[e] = i == j && !k.is_dual[i] ? 3.0 * old + 1.0 : (!k.is_dual[i] ? 0.5 * old : old);
    const double d = k.a[e] - old;
    k.dense(i, j) += d;
    if (i != j) k.dense(j, i) += d;
  }
  const kkt::FactorInfo info = kkt::factor(sym.data(), k.a.data(), f.data(), 1e-12, 1e-8);
  EXPECT_EQ(info.negative, dense_negative(k.dense));
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(k.n, -1.0, 2.0), x = b;
  kkt::solve(sym.data(), f.data(), x.data(), work.data(), 1);
  EXPECT_LT((k.dense * x - b).lpNorm<Eigen::Infinity>(), 1e-10);
}

TEST(BlockLdl, AnIndexOutsideTheMatrixIsAnError) {
  const std::vector<int> irn = {1, 3}, icn = {1, 1};
  const std::vector<double> a = {1.0, 2.0};
  EXPECT_THROW(kkt::analyze(2, 2, irn.data(), icn.data(), a.data(), {0, 1}), std::runtime_error);
}

TEST(BlockLdl, SupernodalFactorOfALongBandedSystemMatchesDenseEigen) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Kkt k = banded_kkt(30, 9, 5, seed);
    const int nz = static_cast<int>(k.a.size());
    std::vector<int> sym = kkt::analyze(k.n, nz, k.irn.data(), k.icn.data(), k.a.data(), k.is_dual);
    // Wide panels (the dense kernels' 8 × 4 tiles and their edges), far fewer supernodes than rows.
    std::printf("seed %u: n %d, %d supernodes, widest %d columns, %d rows\n", seed, k.n,
                sym[kkt::layout::kSupers], sym[kkt::layout::kMaxWidth], sym[kkt::layout::kMaxRows]);
    EXPECT_GE(sym[kkt::layout::kMaxWidth], 16);
    EXPECT_LT(sym[kkt::layout::kSupers], k.n / 4);
    std::vector<double> f(kkt::factor_size(sym.data())), work(kkt::solve_workspace(sym.data()));
    const kkt::FactorInfo info = kkt::factor(sym.data(), k.a.data(), f.data(), 1e-12, 1e-8);
    EXPECT_EQ(info.negative, dense_negative(k.dense)) << "seed " << seed;
    EXPECT_EQ(info.regularized, 0) << "seed " << seed;
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(k.n, -1.0, 1.0).array().sin();
    const Eigen::VectorXd exact = k.dense.partialPivLu().solve(b);
    Eigen::VectorXd x = b;
    kkt::solve(sym.data(), f.data(), x.data(), work.data(), 0);  // no refinement: the factor alone
    EXPECT_LT((x - exact).lpNorm<Eigen::Infinity>(), 1e-8 * (1 + exact.lpNorm<Eigen::Infinity>())) << "seed " << seed;
  }
}

namespace {

// FNV-1a over an analysis' arrays (perm, pivot, the supernodes, their rows and the slots; not the
// header, which grew a field with the scaled pairing).
std::uint32_t analysis_hash(const std::vector<int>& sym) {
  const kkt::layout::Offsets L(sym.data());
  std::uint32_t h = 2166136261u;
  auto mix = [&](std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) h = (h ^ static_cast<std::uint32_t>(sym[i])) * 16777619u;
  };
  mix(L.perm, L.super_of), mix(L.start, L.lx), mix(L.slot, L.row);
  return h;
}

// The accuracy test of the MA27 stand-in (kkt/ma27_abi.cpp) on its test vector: the residual
// ratio after the solve and after one refinement step.
struct Accuracy {
  double before = 0, after = 0;
  bool passes() const { return before <= 1e-10 || after <= 1e-10 || after <= 0.1 * before; }
};
Accuracy accuracy(const std::vector<int>& sym, const std::vector<double>& f, int n) {
  std::vector<double> b(n), x, r(n), work(kkt::solve_workspace(sym.data()));
  for (int i = 0; i < n; ++i) b[i] = 1.0 + 0.5 * std::sin(1.3 * i);
  Accuracy acc;
  x = b;
  kkt::solve(sym.data(), f.data(), x.data(), work.data());
  acc.before = kkt::residual_ratio(sym.data(), f.data(), b.data(), x.data(), r.data());
  x = b;
  kkt::solve(sym.data(), f.data(), x.data(), work.data(), 1);
  acc.after = kkt::residual_ratio(sym.data(), f.data(), b.data(), x.data(), r.data());
  return acc;
}

}  // namespace

// The pairing that every factorization tries first is today's, entry for entry: hashes of the
// analyses of three matrices, taken with the block LDLᵀ before the scaled pairing existed. The
// numeric factorization did not change, so equal analyses give bit-identical factors (the ROM
// planner's closed-loop figures depend on them).
TEST(BlockLdl, TheLargestEntryPairingIsTheOneBeforeTheScaledPairingExisted) {
  const Kkt r = random_kkt(40, 15, 7, 0.0), b = banded_kkt(30, 9, 5, 1);
  const romopt::test::WarmStartKkt w = romopt::test::warm_start_kkt(20, 3);
  const auto analysis = [](int n, const std::vector<int>& irn, const std::vector<int>& icn, const std::vector<double>& a,
                           const std::vector<char>& is_dual) {
    return kkt::analyze(n, static_cast<int>(a.size()), irn.data(), icn.data(), a.data(), is_dual);
  };
  const std::vector<int> sr = analysis(r.n, r.irn, r.icn, r.a, r.is_dual), sb = analysis(b.n, b.irn, b.icn, b.a, b.is_dual),
                         sw = analysis(w.n, w.irn, w.icn, w.a, w.is_dual);
  EXPECT_EQ(analysis_hash(sr), 2755558786u);
  EXPECT_EQ(analysis_hash(sb), 1741793525u);
  EXPECT_EQ(analysis_hash(sw), 2014890150u);
  EXPECT_EQ(kkt::pairing_of(sr.data()), kkt::Pairing::kLargest);
  // The default is the largest-entry rule, and the scaled one pairs differently here.
  const std::vector<int> explicit_largest = kkt::analyze(w.n, static_cast<int>(w.a.size()), w.irn.data(), w.icn.data(),
                                                         w.a.data(), w.is_dual, kkt::Pairing::kLargest);
  EXPECT_EQ(explicit_largest, sw);
  const std::vector<int> scaled = kkt::analyze(w.n, static_cast<int>(w.a.size()), w.irn.data(), w.icn.data(), w.a.data(),
                                               w.is_dual, kkt::Pairing::kScaled);
  EXPECT_EQ(kkt::pairing_of(scaled.data()), kkt::Pairing::kScaled);
  EXPECT_NE(analysis_hash(scaled), analysis_hash(sw));
}

// On a Cassie-like warm-start matrix (warm_start_kkt.h: Σ from 1e-11 to 2e9), the largest-entry
// pairing leaves weak rows as 1 × 1 pivots: regularized, and the stand-in's accuracy test fails
// (as Cassie's warm-start factorizations failed it, and went to MUMPS). The scaled pairing pairs them: no
// pivot regularized, the inertia of the dense eigenvalues, and the solve (one refinement step, as
// Ipopt takes at least one) within 1e3 · cond · ε of a dense solve, measured in the equilibrated
// matrix's variables (cond: its condition number, about 1e5; the raw matrix's is 1e14 or more,
// too large for a dense reference to mean anything).
TEST(BlockLdl, TheScaledPairingHoldsOnAWarmStartWhereTheLargestEntryPairingFails) {
  for (unsigned seed = 2; seed <= 4; ++seed) {
    const romopt::test::WarmStartKkt k = romopt::test::warm_start_kkt(20, seed);
    const int nz = static_cast<int>(k.a.size());
    const Eigen::VectorXd d = romopt::test::equilibration(k.dense);
    const Eigen::MatrixXd scaled = d.asDiagonal() * k.dense * d.asDiagonal();
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(scaled).eigenvalues();
    const double cond = ev.cwiseAbs().maxCoeff() / ev.cwiseAbs().minCoeff();
    ASSERT_LT(cond, 1e7) << "seed " << seed << ": the reference would not be accurate";
    const int negative = static_cast<int>((ev.array() < 0).count());
    Eigen::VectorXd b(k.n);
    for (int i = 0; i < k.n; ++i) b(i) = std::cos(0.7 * i);
    const Eigen::VectorXd y = scaled.fullPivLu().solve(d.asDiagonal() * b);  // x = D y

    std::vector<int> sym = kkt::analyze(k.n, nz, k.irn.data(), k.icn.data(), k.a.data(), k.is_dual);
    std::vector<double> f(kkt::factor_size(sym.data()));
    kkt::FactorInfo info = kkt::factor(sym.data(), k.a.data(), f.data(), 1e-12, 1e-8);
    EXPECT_GT(info.regularized, 0) << "seed " << seed;
    const Accuracy largest = accuracy(sym, f, k.n);
    EXPECT_FALSE(largest.passes()) << "seed " << seed << ": " << largest.before << " -> " << largest.after;

    sym = kkt::analyze(k.n, nz, k.irn.data(), k.icn.data(), k.a.data(), k.is_dual, kkt::Pairing::kScaled);
    f.assign(kkt::factor_size(sym.data()), 0.0);
    info = kkt::factor(sym.data(), k.a.data(), f.data(), 1e-12, 1e-8);
    EXPECT_EQ(info.regularized, 0) << "seed " << seed;
    EXPECT_EQ(info.negative, negative) << "seed " << seed;
    const Accuracy acc = accuracy(sym, f, k.n);
    EXPECT_LT(acc.before, 1e-11) << "seed " << seed;
    EXPECT_TRUE(acc.passes()) << "seed " << seed;
    Eigen::VectorXd x = b;
    std::vector<double> work(kkt::solve_workspace(sym.data()));
    kkt::solve(sym.data(), f.data(), x.data(), work.data(), 1);
    const Eigen::VectorXd error = d.cwiseInverse().asDiagonal() * x - y;
    EXPECT_LT(error.lpNorm<Eigen::Infinity>(), 1e3 * cond * 2.2e-16 * y.lpNorm<Eigen::Infinity>()) << "seed " << seed;
  }
}
