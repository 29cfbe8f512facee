// The block LDLᵀ behind MA27's calling convention (plugins/solvers/ipopt/kkt/ma27_abi.cpp), called
// as Ipopt 3.11 calls it: MA27AD's size estimates, MA27BD's IFLAG −3/−4 answer to a workspace
// that is too small (with the size it needs), the factorization's inertia (INFO(15)) and MA27CD's
// solve, against dense Eigen. The library is loaded by its path, as the ipopt plugin loads it.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <string>
#include <vector>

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
  const long before = fallbacks();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const System s = saddle_point(12 + 2 * static_cast<int>(seed), 3 + static_cast<int>(seed), seed);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(s.n, -1.0, 2.0);
    const Factored f = factor_and_solve(lib, s, b);
    ASSERT_EQ(f.iflag, 0) << seed;
    EXPECT_LT((s.dense * f.x - b).lpNorm<Eigen::Infinity>(), 1e-9 * (1 + b.lpNorm<Eigen::Infinity>())) << seed;
  }
  EXPECT_EQ(fallbacks() - before, 0) << "a well-conditioned saddle-point system went to MUMPS";

  System tiny;
  const double eps = 1e-13;
  tiny.n = 2, tiny.primal = 2;
  tiny.irn = {1, 2}, tiny.icn = {1, 2}, tiny.a = {eps, eps};
  tiny.dense = eps * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd b = (Eigen::VectorXd(2) << 1.0, 2.0).finished();
  const Factored f = factor_and_solve(lib, tiny, b);
  ASSERT_EQ(f.iflag, 0);
  EXPECT_EQ(fallbacks() - before, 1);
  EXPECT_EQ(f.negative, 0);
  const Eigen::VectorXd exact = b / eps;
  EXPECT_LT((f.x - exact).lpNorm<Eigen::Infinity>(), 1e-9 * exact.lpNorm<Eigen::Infinity>()) << f.x.transpose();
  dlclose(lib.handle);
}
