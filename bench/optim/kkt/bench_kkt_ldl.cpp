// The KKT systems of one Ipopt solve (dumped by libromopt_kkt_dump.so), factored by MUMPS as
// Ipopt 3.11 calls it and by the ipopt plugin's block LDLT (plugins/solvers/ipopt/kkt/block_ldl.h:
// fixed 2 × 2 pivots from a dual–primal matching). Prints, per matrix: both factor and solve
// times, both inertias, and block_ldl's residual on the dumped matrix after 0, 1 and 2 steps of
// iterative refinement; then the totals.
//   bench_kkt_ldl DIR PRIMAL [PIVTOL DELTA]
// PRIMAL: how many leading rows are primal (Ipopt's x and slacks: n + the number of inequality
// constraints; 910 for the five-link of bench_trajopt). The pairing is chosen on the first matrix
// and kept, as a solver would between factorizations.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_kkt_ldl DIR PRIMAL [PIVTOL DELTA]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const int primal = std::atoi(argv[2]);
  const double pivtol = argc > 3 ? std::atof(argv[3]) : 1e-12, delta = argc > 4 ? std::atof(argv[4]) : 1e-8;
  try {
    namespace kkt = romopt::plugins::ipopt::kkt;
    std::vector<int> sym;
    std::vector<double> fac, work;
    std::vector<int> irn, icn;
    int count = 0, agree = 0;
    double worst1 = 0, sum_f = 0, sum_s = 0, sum_mf = 0, sum_ms = 0;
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
      }
      const auto t0 = Clock::now();
      const kkt::FactorInfo info = kkt::factor(sym.data(), m.a.data(), fac.data(), pivtol, delta);
      const int negative = info.negative;
      const auto t1 = Clock::now();
      std::vector<double> x = m.b, resid;
      kkt::solve(sym.data(), fac.data(), x.data(), work.data());
      const auto t2 = Clock::now();
      double ratio[3];
      for (int step = 0; step < 3; ++step) {
        ratio[step] = residual_ratio(m, x, resid);
        kkt::solve(sym.data(), fac.data(), resid.data(), work.data());
        for (int i = 0; i < m.n; ++i) x[i] += resid[i];
      }
      double mf = 0, msol = 0;
      const int mumps_negative = mumps(m, mf, msol);
      std::printf("K%03d  block LDL factor %.2f ms solve %.3f ms, negative %d, regularized %d, residual %.0e %.0e %.0e"
                  "  |  MUMPS factor %.2f ms solve %.3f ms, negative %d\n",
                  f, ms(t0, t1), ms(t1, t2), negative, info.regularized, ratio[0], ratio[1], ratio[2], mf, msol,
                  mumps_negative);
      ++count, agree += negative == mumps_negative, worst1 = std::max(worst1, ratio[1]);
      sum_f += ms(t0, t1), sum_s += ms(t1, t2), sum_mf += mf, sum_ms += msol;
    }
    if (!count) {
      std::fprintf(stderr, "bench_kkt_ldl: no %s/K000.txt (dump one with libromopt_kkt_dump.so)\n", dir.c_str());
      return 1;
    }
    std::printf("%d matrices: inertia agrees with MUMPS on %d; worst residual after one refinement %.0e; mean factor "
                "%.2f ms (MUMPS %.2f), mean solve %.3f ms (MUMPS %.3f)\n",
                count, agree, worst1, sum_f / count, sum_mf / count, sum_s / count, sum_ms / count);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_kkt_ldl: %s\n", e.what());
    return 1;
  }
  return 0;
}
