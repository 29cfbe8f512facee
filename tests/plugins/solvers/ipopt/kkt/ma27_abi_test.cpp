// The block LDLᵀ behind MA27's calling convention (plugins/solvers/ipopt/kkt/ma27_abi.cpp), called
// as Ipopt 3.11 calls it: MA27AD's size estimates, MA27BD's IFLAG −3/−4 answer to a workspace
// that is too small (with the size it needs), the factorization's inertia (INFO(15)) and MA27CD's
// solve, against dense Eigen; how many factorizations were analysed again or went to MUMPS; and
// that a factorization that passes the accuracy test is the block LDLᵀ's own, bit for bit. The
// library is loaded by its path, as the ipopt plugin loads it.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "block_ldl.h"
#include "warm_start_kkt.h"

namespace {

using Ma27ad = void (*)(int*, int*, const int*, const int*, int*, int*, int*, int*, int*, int*, int*, double*, int*,
                        double*);
using Ma27bd = void (*)(int*, int*, const int*, const int*, double*, int*, int*, int*, int*, int*, int*, int*, int*,
                        double*, int*);
using Ma27cd = void (*)(int*, double*, int*, int*, int*, double*, int*, double*, int*, int*, int*, double*);
using SetLayout = void (*)(int, int);
using Fallbacks = long (*)();

struct Library {
  void* handle = dlopen(ROMOPT_IPOPT_KKT_LIB, RTLD_NOW | RTLD_LOCAL);
  template <class F>
  F get(const char* name) const {
    return handle ? reinterpret_cast<F>(dlsym(handle, name)) : nullptr;
  }
};

// A saddle-point matrix [H, Jᵀ; J, 0] (lower triangle, 1-based, H indefinite) and its dense copy.
struct System {
  int n = 0, primal = 0;
  std::vector<int> irn, icn;
  std::vector<double> a;
  Eigen::MatrixXd dense;
};

System saddle_point(int primal, int dual, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::bernoulli_distribution keep(0.3);
  System s;
  s.n = primal + dual, s.primal = primal;
  s.dense = Eigen::MatrixXd::Zero(s.n, s.n);
  auto add = [&](int i, int j, double v) {
    s.irn.push_back(i + 1), s.icn.push_back(j + 1), s.a.push_back(v);
    s.dense(i, j) += v;
    if (i != j) s.dense(j, i) += v;
  };
  for (int i = 0; i < primal; ++i) {
    add(i, i, 1.5 + u(rng));
    for (int j = 0; j < i; ++j)
      if (keep(rng)) add(i, j, u(rng));
  }
  for (int d = 0; d < dual; ++d) {
    add(primal + d, 2 * d, 2.0 + u(rng));  // full row rank
    for (int j = 0; j < primal; ++j)
      if (j != 2 * d && keep(rng)) add(primal + d, j, u(rng));
  }
  return s;
}

}  // namespace

TEST(BlockLdlAsMa27, AsksForMoreWorkspaceThenFactorsAndSolvesAsIpoptCallsIt) {
  const Library lib;
  ASSERT_NE(lib.handle, nullptr) << dlerror();
  const auto set_layout = lib.get<SetLayout>("romopt_kkt_set_layout");
  const auto ma27ad = lib.get<Ma27ad>("ma27ad_");
  const auto ma27bd = lib.get<Ma27bd>("ma27bd_");
  const auto ma27cd = lib.get<Ma27cd>("ma27cd_");
  ASSERT_TRUE(set_layout && ma27ad && ma27bd && ma27cd);

  System s = saddle_point(24, 9, 3);
  int n = s.n, nz = static_cast<int>(s.a.size());
  set_layout(n, s.primal);
  int icntl[30] = {}, info[20] = {}, nsteps = 0, iflag = 0, maxfrt = 0;
  double cntl[5] = {}, ops = 0;
  std::vector<int> ikeep(3 * n), iw1(2 * n), iw(2 * (2 * nz + 3 * n + 1));
  int liw = static_cast<int>(iw.size());
  ma27ad(&n, &nz, s.irn.data(), s.icn.data(), iw.data(), &liw, ikeep.data(), iw1.data(), &nsteps, &iflag, icntl, cntl,
         info, &ops);
  ASSERT_EQ(iflag, 0);
  ASSERT_GT(info[4], nz);  // the recommended LA and LIW
  ASSERT_GT(info[5], 0);

  // IW too small: IFLAG −3 and the length it needs.
  iw.assign(16, 0);
  liw = 16;
  std::vector<double> a(s.a.begin(), s.a.end());
  int la = nz;
  ma27bd(&n, &nz, s.irn.data(), s.icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps, &maxfrt,
         iw1.data(), icntl, cntl, info);
  ASSERT_EQ(info[0], -3);
  ASSERT_GT(info[1], 16);
  // IW large enough, A too small (only the values): IFLAG −4 and the length it needs.
  liw = info[1];
  iw.assign(liw, 0);
  ma27bd(&n, &nz, s.irn.data(), s.icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps, &maxfrt,
         iw1.data(), icntl, cntl, info);
  ASSERT_EQ(info[0], -4);
  ASSERT_GT(info[1], nz);
  // Both large enough (new arrays, the values written again, as Ipopt does): factored.
  la = info[1];
  a.assign(la, 0.0);
  std::copy(s.a.begin(), s.a.end(), a.begin());
  iw.assign(liw, 0);
  ma27bd(&n, &nz, s.irn.data(), s.icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps, &maxfrt,
         iw1.data(), icntl, cntl, info);
  ASSERT_EQ(info[0], 0);
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.dense).eigenvalues();
  EXPECT_EQ(info[14], static_cast<int>((eig.array() < 0).count()));  // INFO(15): the inertia

  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -2.0, 1.0), x = b;
  std::vector<double> w(maxfrt);
  ma27cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x.data(), iw1.data(), &nsteps, icntl, cntl);
  const Eigen::VectorXd exact = s.dense.partialPivLu().solve(b);
  EXPECT_LT((x - exact).lpNorm<Eigen::Infinity>(), 1e-9 * (1 + exact.lpNorm<Eigen::Infinity>()));

  // New values on the same pattern: the analysis in IW is kept, and the factor follows them.
  for (size_t k = 0; k < s.a.size(); ++k)
    if (s.irn[k] == s.icn[k] && s.irn[k] <= s.primal) {
      s.a[k] += 3.0;
      s.dense(s.irn[k] - 1, s.irn[k] - 1) += 3.0;
    }
  std::copy(s.a.begin(), s.a.end(), a.begin());
  ma27bd(&n, &nz, s.irn.data(), s.icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps, &maxfrt,
         iw1.data(), icntl, cntl, info);
  ASSERT_EQ(info[0], 0);
  x = b;
  ma27cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x.data(), iw1.data(), &nsteps, icntl, cntl);
  EXPECT_LT((s.dense * x - b).lpNorm<Eigen::Infinity>(), 1e-9 * (1 + b.lpNorm<Eigen::Infinity>()));
  dlclose(lib.handle);
}

TEST(BlockLdlAsMa27, ASystemOfAnotherSizeThanTheLayoutIsRefused) {
  const Library lib;
  ASSERT_NE(lib.handle, nullptr) << dlerror();
  const auto set_layout = lib.get<SetLayout>("romopt_kkt_set_layout");
  const auto ma27ad = lib.get<Ma27ad>("ma27ad_");
  ASSERT_TRUE(set_layout && ma27ad);
  const System s = saddle_point(6, 2, 1);
  int n = s.n, nz = static_cast<int>(s.a.size());
  set_layout(n + 1, s.primal);
  int icntl[30] = {}, info[20] = {}, nsteps = 0, iflag = 0;
  double cntl[5] = {}, ops = 0;
  std::vector<int> ikeep(3 * n), iw1(2 * n), iw(4 * nz + 6 * n + 2);
  int liw = static_cast<int>(iw.size());
  testing::internal::CaptureStderr();
  ma27ad(&n, &nz, s.irn.data(), s.icn.data(), iw.data(), &liw, ikeep.data(), iw1.data(), &nsteps, &iflag, icntl, cntl,
         info, &ops);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_LT(iflag, 0);
  EXPECT_NE(err.find("kkt_solver"), std::string::npos) << err;
  dlclose(lib.handle);
}

namespace {

struct Factored {
  int iflag = 0;
  int negative = -1;  ///< INFO(15)
  Eigen::VectorXd x;  ///< the solve of b
};

/// MA27AD, MA27BD (workspaces grown on IFLAG −3/−4, as Ipopt grows them) and MA27CD on `s`.
Factored factor_and_solve(const Library& lib, const System& s, const Eigen::VectorXd& b) {
  const auto set_layout = lib.get<SetLayout>("romopt_kkt_set_layout");
  const auto ma27ad = lib.get<Ma27ad>("ma27ad_");
  const auto ma27bd = lib.get<Ma27bd>("ma27bd_");
  const auto ma27cd = lib.get<Ma27cd>("ma27cd_");
  Factored r;
  int n = s.n, nz = static_cast<int>(s.a.size());
  set_layout(n, s.primal);
  int icntl[30] = {}, info[20] = {}, nsteps = 0, iflag = 0, maxfrt = 0;
  double cntl[5] = {}, ops = 0;
  std::vector<int> ikeep(3 * n), iw1(2 * n), iw(2 * (2 * nz + 3 * n + 1));
  int liw = static_cast<int>(iw.size());
  ma27ad(&n, &nz, s.irn.data(), s.icn.data(), iw.data(), &liw, ikeep.data(), iw1.data(), &nsteps, &iflag, icntl, cntl,
         info, &ops);
  r.iflag = iflag;
  if (iflag != 0) return r;
  int la = info[4];
  liw = info[5];
  std::vector<double> a;
  for (int attempt = 0; attempt < 4; ++attempt) {
    a.assign(la, 0.0);
    std::copy(s.a.begin(), s.a.end(), a.begin());
    iw.assign(liw, 0);
    ma27bd(&n, &nz, s.irn.data(), s.icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps, &maxfrt,
           iw1.data(), icntl, cntl, info);
    if (info[0] == -3) liw = info[1];
    else if (info[0] == -4) la = info[1];
    else break;
  }
  r.iflag = info[0];
  if (info[0] != 0) return r;
  r.negative = info[14];
  r.x = b;
  std::vector<double> w(std::max(maxfrt, 1));
  ma27cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, r.x.data(), iw1.data(), &nsteps, icntl, cntl);
  return r;
}

}  // namespace

// The fall-back to MUMPS is taken exactly when the block LDLᵀ's fixed pivots are not accurate
// enough: none on well-conditioned saddle-point systems, one for ε I with ε = 1e-13, whose pivots
// (below the block LDLᵀ's 1e-12) become its δ = 1e-8: the solve is δ/ε times too small and a
// refinement step only halves the residual. MUMPS then gives that system's inertia and solve.
TEST(BlockLdlAsMa27, FallsBackToMumpsExactlyWhenItsPivotsAreInaccurate) {
  const Library lib;
  ASSERT_NE(lib.handle, nullptr) << dlerror();
  const auto fallbacks = lib.get<Fallbacks>("romopt_kkt_fallbacks");
  ASSERT_TRUE(fallbacks && lib.get<SetLayout>("romopt_kkt_set_layout") && lib.get<Ma27ad>("ma27ad_"));
  const auto reanalyses = lib.get<Fallbacks>("romopt_kkt_reanalyses");
  ASSERT_TRUE(reanalyses);
  const long before = fallbacks(), reanalysed = reanalyses();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const System s = saddle_point(12 + 2 * static_cast<int>(seed), 3 + static_cast<int>(seed), seed);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(s.n, -1.0, 2.0);
    const Factored f = factor_and_solve(lib, s, b);
    ASSERT_EQ(f.iflag, 0) << seed;
    EXPECT_LT((s.dense * f.x - b).lpNorm<Eigen::Infinity>(), 1e-9 * (1 + b.lpNorm<Eigen::Infinity>())) << seed;
  }
  EXPECT_EQ(fallbacks() - before, 0) << "a well-conditioned saddle-point system went to MUMPS";
  EXPECT_EQ(reanalyses() - reanalysed, 0);

  System tiny;
  const double eps = 1e-13;
  tiny.n = 2, tiny.primal = 2;
  tiny.irn = {1, 2}, tiny.icn = {1, 2}, tiny.a = {eps, eps};
  tiny.dense = eps * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd b = (Eigen::VectorXd(2) << 1.0, 2.0).finished();
  const Factored f = factor_and_solve(lib, tiny, b);
  ASSERT_EQ(f.iflag, 0);
  EXPECT_EQ(fallbacks() - before, 1);
  EXPECT_EQ(reanalyses() - reanalysed, 1);  // the scaled pairing first: no duals, the same pivots, the same failure
  EXPECT_EQ(f.negative, 0);
  const Eigen::VectorXd exact = b / eps;
  EXPECT_LT((f.x - exact).lpNorm<Eigen::Infinity>(), 1e-9 * exact.lpNorm<Eigen::Infinity>()) << f.x.transpose();
  dlclose(lib.handle);
}

namespace {

// One analysis' life in the stand-in, as Ipopt drives it: MA27AD once, then MA27BD (workspaces
// grown on IFLAG −3/−4) and MA27CD per matrix of the same pattern.
struct Session {
  const Library& lib;
  int n, nz, la = 0, liw = 0, maxfrt = 0, nsteps = 0, icntl[30] = {}, info[20] = {};
  double cntl[5] = {};
  std::vector<int> irn, icn, ikeep, iw, iw1;
  std::vector<double> a;

  Session(const Library& l, int n_, int primal, const std::vector<int>& irn_, const std::vector<int>& icn_)
      : lib(l), n(n_), nz(static_cast<int>(irn_.size())), irn(irn_), icn(icn_), ikeep(3 * n_), iw1(2 * n_) {
    lib.get<SetLayout>("romopt_kkt_set_layout")(n, primal);
    int iflag = 0, liw0 = 0;
    double ops = 0;
    lib.get<Ma27ad>("ma27ad_")(&n, &nz, irn.data(), icn.data(), iw.data(), &liw0, ikeep.data(), iw1.data(), &nsteps,
                               &iflag, icntl, cntl, info, &ops);
    EXPECT_EQ(iflag, 0);
    la = 5 * info[4], liw = 5 * info[5];  // Ipopt's ma27_la_init_factor and ma27_liw_init_factor
    a.assign(la, 0.0), iw.assign(liw, 0);
  }
  // MA27BD on the values v; returns INFO(15), or −1 when it fails.
  int factor(const std::vector<double>& v) {
    for (int attempt = 0; attempt < 6; ++attempt) {
      std::copy(v.begin(), v.end(), a.begin());
      lib.get<Ma27bd>("ma27bd_")(&n, &nz, irn.data(), icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps,
                                 &maxfrt, iw1.data(), icntl, cntl, info);
      if (info[0] == -3) liw = std::max(2 * liw, info[1]), iw.assign(liw, 0);
      else if (info[0] == -4) la = std::max(2 * la, info[1]), a.assign(la, 0.0);
      else break;
    }
    return info[0] < 0 ? -1 : info[14];
  }
  void solve(double* x) {
    std::vector<double> w(std::max(maxfrt, 1));
    lib.get<Ma27cd>("ma27cd_")(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x, iw1.data(), &nsteps, icntl,
                               cntl);
  }
};

}  // namespace

// Cassie-like warm starts (warm_start_kkt.h), on which the largest-entry pairing fails the
// accuracy test (block_ldl_test.cpp): each is analysed again with the scaled pairing, and holds
// without MUMPS. Its inertia is the dense eigenvalues', and its solve (one refinement step, as
// Ipopt takes at least one) is within 1e3 · cond · ε of a dense solve of the equilibrated matrix,
// in that matrix's variables. The next matrix of the same pattern (the pinned rows' Σ and the
// weak rows' diagonal changed) keeps the new analysis: no analysis and no MUMPS.
TEST(BlockLdlAsMa27, AWarmStartIsAnalysedAgainAndHoldsWithoutMumps) {
  const Library lib;
  ASSERT_NE(lib.handle, nullptr) << dlerror();
  const auto fallbacks = lib.get<Fallbacks>("romopt_kkt_fallbacks");
  const auto reanalyses = lib.get<Fallbacks>("romopt_kkt_reanalyses");
  ASSERT_TRUE(fallbacks && reanalyses);
  for (unsigned seed = 2; seed <= 4; ++seed) {
    romopt::test::WarmStartKkt k = romopt::test::warm_start_kkt(20, seed);
    Session session(lib, k.n, k.primal, k.irn, k.icn);
    for (int round = 0; round < 2; ++round) {
      if (round == 1)
        for (std::size_t e = 0; e < k.a.size(); ++e) {
          const int i = k.irn[e] - 1;
          if (i != k.icn[e] - 1 || k.is_dual[i]) continue;
          const double old = k.a[e], v = old > 1e8 ? 1.5 * old : old < 1e-10 ? 0.5 * old : old;
          k.a[e] = v, k.dense(i, i) += v - old;
        }
      const long fallbacks0 = fallbacks(), reanalyses0 = reanalyses();
      const int negative = session.factor(k.a);
      EXPECT_EQ(fallbacks() - fallbacks0, 0) << "seed " << seed << ", round " << round;
      EXPECT_EQ(reanalyses() - reanalyses0, round == 0 ? 1 : 0) << "seed " << seed << ", round " << round;
      const Eigen::VectorXd d = romopt::test::equilibration(k.dense);
      const Eigen::MatrixXd scaled = d.asDiagonal() * k.dense * d.asDiagonal();
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(scaled).eigenvalues();
      const double cond = ev.cwiseAbs().maxCoeff() / ev.cwiseAbs().minCoeff();
      ASSERT_LT(cond, 1e7) << "seed " << seed << ": the reference would not be accurate";
      EXPECT_EQ(negative, static_cast<int>((ev.array() < 0).count())) << "seed " << seed << ", round " << round;
      Eigen::VectorXd b(k.n);
      for (int i = 0; i < k.n; ++i) b(i) = std::cos(0.7 * i);
      const Eigen::VectorXd y = scaled.fullPivLu().solve(d.asDiagonal() * b);
      Eigen::VectorXd x = b;
      session.solve(x.data());
      Eigen::VectorXd r = b - k.dense * x;
      session.solve(r.data());
      x += r;
      const Eigen::VectorXd error = d.cwiseInverse().asDiagonal() * x - y;
      EXPECT_LT(error.lpNorm<Eigen::Infinity>(), 1e3 * cond * 2.2e-16 * y.lpNorm<Eigen::Infinity>())
          << "seed " << seed << ", round " << round;
    }
  }
  dlclose(lib.handle);
}

// A factorization that passes the accuracy test with the first analysis is the block LDLᵀ's own,
// bit for bit: the stand-in's solve equals analyze (largest-entry pairing), factor (pivot
// tolerance 1e-12, δ 1e-8) and solve called directly, with nothing analysed again and nothing
// sent to MUMPS, on a second matrix of the pattern too. (What the ROM planner's closed-loop
// figures rely on.)
TEST(BlockLdlAsMa27, APassingFactorizationIsTheDirectFactorBitForBit) {
  namespace kkt = romopt::plugins::ipopt::kkt;
  const Library lib;
  ASSERT_NE(lib.handle, nullptr) << dlerror();
  const auto fallbacks = lib.get<Fallbacks>("romopt_kkt_fallbacks");
  const auto reanalyses = lib.get<Fallbacks>("romopt_kkt_reanalyses");
  ASSERT_TRUE(fallbacks && reanalyses);
  const long fallbacks0 = fallbacks(), reanalyses0 = reanalyses();
  System s = saddle_point(60, 25, 11);
  std::vector<char> is_dual(s.n, 0);
  for (int i = s.primal; i < s.n; ++i) is_dual[i] = 1;
  Session session(lib, s.n, s.primal, s.irn, s.icn);
  const std::vector<int> sym = kkt::analyze(s.n, static_cast<int>(s.a.size()), s.irn.data(), s.icn.data(), s.a.data(),
                                            is_dual);  // the first matrix's pairing, kept
  for (int round = 0; round < 2; ++round) {
    if (round == 1)
      for (std::size_t e = 0; e < s.a.size(); ++e)
        if (s.irn[e] == s.icn[e] && s.irn[e] <= s.primal) s.a[e] *= 1.7;
    const int negative = session.factor(s.a);
    std::vector<double> f(kkt::factor_size(sym.data())), work(kkt::solve_workspace(sym.data()));
    const kkt::FactorInfo info = kkt::factor(sym.data(), s.a.data(), f.data(), 1e-12, 1e-8);
    EXPECT_EQ(negative, info.negative) << "round " << round;
    Eigen::VectorXd direct = Eigen::VectorXd::LinSpaced(s.n, -1.0, 3.0), through = direct;
    kkt::solve(sym.data(), f.data(), direct.data(), work.data());
    session.solve(through.data());
    EXPECT_EQ(std::memcmp(direct.data(), through.data(), sizeof(double) * s.n), 0)
        << "round " << round << ": " << (direct - through).lpNorm<Eigen::Infinity>();
  }
  EXPECT_EQ(fallbacks() - fallbacks0, 0);
  EXPECT_EQ(reanalyses() - reanalyses0, 0);
  dlclose(lib.handle);
}
