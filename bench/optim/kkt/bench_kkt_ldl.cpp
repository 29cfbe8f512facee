// The KKT systems of one Ipopt solve (dumped by libromopt_kkt_dump.so), factored by MUMPS as
// Ipopt 3.11 calls it, by the ipopt plugin's block LDLT with the first matrix's fixed pivots
// (plugins/solvers/ipopt/kkt/block_ldl.h: 2 × 2 pivots from a dual–primal matching), and by the
// block LDLT as Ipopt gets it (the MA27 stand-in, kkt/ma27_abi.cpp: the same factor, its accuracy
// test, the re-analysis with the scaled pairing and the MUMPS fall-back), one column per
// library given. Prints, per matrix: factor and solve times, inertias, residuals on the dumped
// matrix after 0, 1 and 2 steps of iterative refinement, and which path the stand-in took; then
// the totals.
//   bench_kkt_ldl DIR PRIMAL [PIVTOL DELTA] [--abi LIB]...
// PRIMAL: how many leading rows are primal (Ipopt's x and slacks: n + the number of inequality
// constraints; 910 for the five-link of bench_trajopt, 2527 for Cassie's). The direct column's
// pairing is chosen on the first matrix and kept, as a solver would between factorizations; the
// stand-in is called as Ipopt calls it (MA27AD once, then MA27BD and MA27CD per matrix, the
// workspaces grown on IFLAG −3/−4). LIB: a build of libromopt_ipopt_kkt.so (default: this
// build's), e.g. an older one, to compare in one run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <dlfcn.h>
#include <dmumps_c.h>

#include "block_ldl.h"

namespace {

using Clock = std::chrono::steady_clock;
double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

struct Matrix {
  int n = 0;
  std::vector<int> r, c;  // 0-based
  std::vector<double> a;
  int mumps_negative = -1;
  std::vector<double> b;
};

bool read_matrix(const std::string& dir, int f, Matrix& m) {
  char name[4096];
  std::snprintf(name, sizeof name, "%s/K%03d.txt", dir.c_str(), f);
  FILE* in = std::fopen(name, "r");
  if (!in) return false;
  int nz = 0;
  bool ok = std::fscanf(in, "%d %d", &m.n, &nz) == 2;
  m.r.resize(nz), m.c.resize(nz), m.a.resize(nz);
  for (int k = 0; ok && k < nz; ++k) {
    ok = std::fscanf(in, "%d %d %lf", &m.r[k], &m.c[k], &m.a[k]) == 3;
    --m.r[k], --m.c[k];
  }
  std::fclose(in);
  if (!ok) throw std::runtime_error(std::string("cannot read ") + name);
  std::snprintf(name, sizeof name, "%s/K%03d.info", dir.c_str(), f);
  if ((in = std::fopen(name, "r"))) {
    if (std::fscanf(in, "neg %d", &m.mumps_negative) != 1) m.mumps_negative = -1;
    std::fclose(in);
  }
  m.b.assign(m.n, 1.0);
  std::snprintf(name, sizeof name, "%s/b%03d.txt", dir.c_str(), f);
  if ((in = std::fopen(name, "r"))) {
    for (int i = 0; i < m.n; ++i)
      if (std::fscanf(in, "%lf", &m.b[i]) != 1) break;
    std::fclose(in);
  }
  return true;
}

std::vector<double> multiply(const Matrix& m, const std::vector<double>& x) {
  std::vector<double> y(m.n, 0.0);
  for (size_t k = 0; k < m.a.size(); ++k) {
    y[m.r[k]] += m.a[k] * x[m.c[k]];
    if (m.r[k] != m.c[k]) y[m.c[k]] += m.a[k] * x[m.r[k]];
  }
  return y;
}

// max|b − Kx| / (max|b| + max|x|), as Ipopt's refinement measures it (infinity norms).
double residual_ratio(const Matrix& m, const std::vector<double>& x, std::vector<double>& resid) {
  const std::vector<double> y = multiply(m, x);
  double rn = 0, bn = 0, xn = 0;
  resid.resize(m.n);
  for (int i = 0; i < m.n; ++i) {
    resid[i] = m.b[i] - y[i];
    rn = std::max(rn, std::abs(resid[i]));
    bn = std::max(bn, std::abs(m.b[i]));
    xn = std::max(xn, std::abs(x[i]));
  }
  return rn / (bn + xn);
}

// MUMPS with Ipopt 3.11.9's settings (symmetric indefinite, its default orderings and scaling,
// mem_percent 1000, pivtol 1e-6): factor and one solve, timed; returns INFOG(12).
int mumps(const Matrix& m, double& factor_ms, double& solve_ms) {
  DMUMPS_STRUC_C id{};
  id.job = -1, id.par = 1, id.sym = 2, id.comm_fortran = -987654;
  dmumps_c(&id);
  id.icntl[0] = id.icntl[1] = id.icntl[2] = -1, id.icntl[3] = 0;
  id.icntl[5] = 7, id.icntl[6] = 7, id.icntl[7] = 77, id.icntl[9] = 0, id.icntl[12] = 1, id.icntl[13] = 1000;
  id.cntl[0] = 1e-6;
  std::vector<int> irn(m.r.size()), jcn(m.c.size());
  for (size_t k = 0; k < irn.size(); ++k) irn[k] = m.r[k] + 1, jcn[k] = m.c[k] + 1;
  std::vector<double> a = m.a, rhs = m.b;
  id.n = m.n, id.nz = static_cast<int>(a.size()), id.irn = irn.data(), id.jcn = jcn.data(), id.a = a.data();
  id.job = 1;
  dmumps_c(&id);
  const auto t0 = Clock::now();
  id.job = 2;
  dmumps_c(&id);
  const auto t1 = Clock::now();
  id.rhs = rhs.data(), id.nrhs = 1, id.lrhs = m.n, id.job = 3;
  dmumps_c(&id);
  const auto t2 = Clock::now();
  const int negative = id.infog[0] < 0 ? -1 : id.infog[11];
  id.job = -2;
  dmumps_c(&id);
  factor_ms = ms(t0, t1), solve_ms = ms(t1, t2);
  return negative;
}


// The MA27 stand-in, loaded by its path (RTLD_LOCAL: several builds can sit side by side), and
// called on one solve's matrices as Ipopt 3.11 calls it.
struct StandIn {
  using Ma27ad = void (*)(int*, int*, const int*, const int*, int*, int*, int*, int*, int*, int*, int*, double*, int*,
                          double*);
  using Ma27bd = void (*)(int*, int*, const int*, const int*, double*, int*, int*, int*, int*, int*, int*, int*, int*,
                          double*, int*);
  using Ma27cd = void (*)(int*, double*, int*, int*, int*, double*, int*, double*, int*, int*, int*, double*);
  using Counter = long (*)();
  std::string path;
  void* handle = nullptr;
  Ma27ad ad = nullptr;
  Ma27bd bd = nullptr;
  Ma27cd cd = nullptr;
  void (*set_layout)(int, int) = nullptr;
  Counter fallbacks = nullptr, reanalyses = nullptr;  // reanalyses: absent before the scaled pairing
  // Ipopt's state between calls.
  int n = 0, nz = 0, la = 0, liw = 0, maxfrt = 0, nsteps = 0, icntl[30] = {};
  double cntl[5] = {};
  std::vector<int> ikeep, iw, iw1;
  std::vector<double> a;
  // Totals.
  double factor_ms = 0, solve_ms = 0, worst1 = 0;
  int agree = 0;
  long fallbacks0 = 0, reanalyses0 = 0;

  explicit StandIn(const std::string& p) : path(p) {
    handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw std::runtime_error("cannot load " + p + ": " + dlerror());
    ad = reinterpret_cast<Ma27ad>(dlsym(handle, "ma27ad_"));
    bd = reinterpret_cast<Ma27bd>(dlsym(handle, "ma27bd_"));
    cd = reinterpret_cast<Ma27cd>(dlsym(handle, "ma27cd_"));
    set_layout = reinterpret_cast<void (*)(int, int)>(dlsym(handle, "romopt_kkt_set_layout"));
    fallbacks = reinterpret_cast<Counter>(dlsym(handle, "romopt_kkt_fallbacks"));
    reanalyses = reinterpret_cast<Counter>(dlsym(handle, "romopt_kkt_reanalyses"));
    if (!ad || !bd || !cd || !set_layout || !fallbacks) throw std::runtime_error(p + " is not the MA27 stand-in");
    fallbacks0 = fallbacks(), reanalyses0 = reanalyses ? reanalyses() : 0;
  }
  long fell_back() const { return fallbacks() - fallbacks0; }
  long reanalysed() const { return reanalyses ? reanalyses() - reanalyses0 : 0; }
  // MA27AD on the first matrix (Ipopt's ma27_liw/la_init_factor 5).
  void start(const std::vector<int>& irn, const std::vector<int>& icn, int n_, int primal) {
    n = n_, nz = static_cast<int>(irn.size());
    set_layout(n, primal);
    ikeep.assign(3 * n, 0), iw1.assign(2 * n, 0);
    int iflag = 0, info[20] = {}, liw0 = 0;
    double ops = 0;
    ad(&n, &nz, irn.data(), icn.data(), iw.data(), &liw0, ikeep.data(), iw1.data(), &nsteps, &iflag, icntl, cntl, info,
       &ops);
    if (iflag != 0) throw std::runtime_error(path + ": MA27AD failed");
    la = 5 * info[4], liw = 5 * info[5];
    a.assign(la, 0.0), iw.assign(liw, 0);
  }
  // MA27BD (grown as Ipopt grows it: ma27_meminc_factor 2, at least what it asks for); returns
  // INFO(15), or −1 when it fails.
  int factor(const Matrix& m, const std::vector<int>& irn, const std::vector<int>& icn) {
    int info[20] = {};
    for (int attempt = 0; attempt < 8; ++attempt) {
      std::copy(m.a.begin(), m.a.end(), a.begin());
      bd(&n, &nz, irn.data(), icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps, &maxfrt, iw1.data(),
         icntl, cntl, info);
      if (info[0] == -3) liw = std::max(2 * liw, info[1]), iw.assign(liw, 0);
      else if (info[0] == -4) la = std::max(2 * la, info[1]), a.assign(la, 0.0);
      else break;
    }
    return info[0] < 0 ? -1 : info[14];
  }
  void solve(double* x) {
    std::vector<double> w(std::max(maxfrt, 1));
    cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x, iw1.data(), &nsteps, icntl, cntl);
  }
};
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> positional, libs;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--abi") && i + 1 < argc) libs.push_back(argv[++i]);
    else positional.push_back(argv[i]);
  }
  if (positional.size() < 2) {
    std::fprintf(stderr, "usage: bench_kkt_ldl DIR PRIMAL [PIVTOL DELTA] [--abi LIB]...\n");
    return 2;
  }
  if (libs.empty()) libs.push_back(ROMOPT_BUILD_PLUGIN_DIR "/ipopt/libromopt_ipopt_kkt.so");
  const std::string dir = positional[0];
  const int primal = std::atoi(positional[1].c_str());
  const double pivtol = positional.size() > 2 ? std::atof(positional[2].c_str()) : 1e-12,
               delta = positional.size() > 3 ? std::atof(positional[3].c_str()) : 1e-8;
  try {
    namespace kkt = romopt::plugins::ipopt::kkt;
    std::vector<StandIn> stand_ins;
    stand_ins.reserve(libs.size());
    for (const std::string& lib : libs) stand_ins.emplace_back(lib);
    std::vector<int> sym;
    std::vector<double> fac, work;
    std::vector<int> irn, icn;
    int count = 0, agree = 0;
    double worst1 = 0, sum_f = 0, sum_s = 0, sum_mf = 0, sum_ms = 0;
    // Residual ratios after 0, 1 and 2 refinement steps, each step's correction from `apply`.
    const auto refine = [](const Matrix& m, std::vector<double>& x, auto apply, double* ratio) {
      std::vector<double> resid;
      for (int step = 0; step < 3; ++step) {
        ratio[step] = residual_ratio(m, x, resid);
        apply(resid.data());
        for (int i = 0; i < m.n; ++i) x[i] += resid[i];
      }
    };
    for (int f = 0;; ++f) {
      Matrix m;
      if (!read_matrix(dir, f, m)) break;
      const int nz = static_cast<int>(m.a.size());
      if (f == 0) {
        std::vector<char> is_dual(m.n);
        for (int i = 0; i < m.n; ++i) is_dual[i] = i >= primal;
        irn.resize(nz), icn.resize(nz);
        for (int k = 0; k < nz; ++k) irn[k] = m.r[k] + 1, icn[k] = m.c[k] + 1;
        const auto t0 = Clock::now();
        sym = kkt::analyze(m.n, nz, irn.data(), icn.data(), m.a.data(), is_dual);
        fac.resize(kkt::factor_size(sym.data())), work.resize(kkt::solve_workspace(sym.data()));
        std::printf("n %d, %d entries; factor %zu doubles, analysis %zu ints, %.1f ms\n", m.n, nz, fac.size(),
                    sym.size(), ms(t0, Clock::now()));
        for (StandIn& s : stand_ins) s.start(irn, icn, m.n, primal);
      }
      const auto t0 = Clock::now();
      const kkt::FactorInfo info = kkt::factor(sym.data(), m.a.data(), fac.data(), pivtol, delta);
      const int negative = info.negative;
      const auto t1 = Clock::now();
      std::vector<double> x = m.b;
      kkt::solve(sym.data(), fac.data(), x.data(), work.data());
      const auto t2 = Clock::now();
      double ratio[3];
      refine(m, x, [&](double* r) { kkt::solve(sym.data(), fac.data(), r, work.data()); }, ratio);
      double mf = 0, msol = 0;
      const int mumps_negative = mumps(m, mf, msol);
      std::printf("K%03d  fixed pivots: factor %.2f ms solve %.3f ms, negative %d, regularized %d, residual %.0e %.0e "
                  "%.0e  |  MUMPS factor %.2f ms solve %.3f ms, negative %d\n",
                  f, ms(t0, t1), ms(t1, t2), negative, info.regularized, ratio[0], ratio[1], ratio[2], mf, msol,
                  mumps_negative);
      ++count, agree += negative == mumps_negative, worst1 = std::max(worst1, ratio[1]);
      sum_f += ms(t0, t1), sum_s += ms(t1, t2), sum_mf += mf, sum_ms += msol;
      for (size_t l = 0; l < stand_ins.size(); ++l) {
        StandIn& s = stand_ins[l];
        const long fb = s.fell_back(), re = s.reanalysed();
        const auto u0 = Clock::now();
        const int neg = s.factor(m, irn, icn);
        const auto u1 = Clock::now();
        std::vector<double> y = m.b;
        s.solve(y.data());
        const auto u2 = Clock::now();
        double r[3];
        refine(m, y, [&](double* v) { s.solve(v); }, r);
        const char* path = s.fell_back() > fb ? "MUMPS" : s.reanalysed() > re ? "re-analysed" : "as analysed";
        std::printf("      stand-in %zu: factor %.2f ms solve %.3f ms, negative %d, residual %.0e %.0e %.0e, %s\n", l,
                    ms(u0, u1), ms(u1, u2), neg, r[0], r[1], r[2], path);
        s.factor_ms += ms(u0, u1), s.solve_ms += ms(u1, u2), s.agree += neg == mumps_negative;
        s.worst1 = std::max(s.worst1, r[1]);
      }
      std::fflush(stdout);
    }
    if (!count) {
      std::fprintf(stderr, "bench_kkt_ldl: no %s/K000.txt (dump one with libromopt_kkt_dump.so)\n", dir.c_str());
      return 1;
    }
    std::printf("%d matrices: fixed pivots: inertia agrees with MUMPS on %d; worst residual after one refinement %.0e; "
                "mean factor %.2f ms (MUMPS %.2f), mean solve %.3f ms (MUMPS %.3f)\n",
                count, agree, worst1, sum_f / count, sum_mf / count, sum_s / count, sum_ms / count);
    for (size_t l = 0; l < stand_ins.size(); ++l) {
      const StandIn& s = stand_ins[l];
      std::printf("stand-in %zu (%s): inertia agrees with MUMPS on %d; worst residual after one refinement %.0e; "
                  "%ld fell back to MUMPS, %ld re-analyses; mean factor %.2f ms, mean solve %.3f ms\n",
                  l, s.path.c_str(), s.agree, s.worst1, s.fell_back(), s.reanalysed(), s.factor_ms / count,
                  s.solve_ms / count);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_kkt_ldl: %s\n", e.what());
    return 1;
  }
  return 0;
}
