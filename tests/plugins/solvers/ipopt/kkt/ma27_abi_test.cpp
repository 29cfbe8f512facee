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
