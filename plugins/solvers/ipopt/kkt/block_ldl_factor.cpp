// The numeric part of the block LDLᵀ (block_ldl.h): a left-looking supernodal factorization with
// the analysis' fixed 1 × 1 and 2 × 2 pivots, and the solves.
//
// For each supernode s, in order:
// - its panel (already holding the matrix's entries) receives the updates of the supernodes d
//   below it whose rows reach its columns: L_d(rows, :) · (L_d D_d)(s's columns, :)ᵀ, one dense
//   product per d, scattered into the panel (each d waits in the list of the next supernode its
//   rows reach, as in CHOLMOD);
// - the panel is factored in place, pivot by pivot, and L·D is kept for the rows below its own
//   columns (the operand of its own updates of later supernodes).
// The dense kernels are compiled for AVX-512, AVX2 with FMA and baseline x86-64, and the one the
// machine runs is picked at load (GCC's target_clones) or on first use (the update product, whose
// register tile differs per instruction set).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "block_ldl.h"
#include "block_ldl_layout.h"

namespace romopt::plugins::ipopt::kkt {

namespace {

using layout::Offsets;

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define ROMOPT_KERNEL __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ROMOPT_KERNEL
#endif

typedef double v4d __attribute__((vector_size(32)));
typedef double v4du __attribute__((vector_size(32), aligned(8)));  // unaligned loads and stores

// Σ a[i] b[i], with four partial sums per lane (a reduction GCC does not vectorize by itself).
__attribute__((always_inline)) inline double dot(const double* a, const double* b, int n) {
  v4d s0 = {0, 0, 0, 0}, s1 = s0;
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    s0 += *reinterpret_cast<const v4du*>(a + i) * *reinterpret_cast<const v4du*>(b + i);
    s1 += *reinterpret_cast<const v4du*>(a + i + 4) * *reinterpret_cast<const v4du*>(b + i + 4);
  }
  s0 += s1;
  double sum = (s0[0] + s0[1]) + (s0[2] + s0[3]);
  for (; i < n; ++i) sum += a[i] * b[i];
  return sum;
}

// C = A · Bᵀ: C m × k (column-major, leading dimension ldc), A m × w (lda), B k × w (ldb).
// Register tiles of 2 vectors of rows × 4 columns (8 accumulators): V is a GCC vector of L
// doubles, loaded and stored unaligned through memcpy (an aligned(8) vector typedef loses its
// attribute as a template argument, and aligned loads fault). Inlined into one function per
// instruction set (below), so that each gets its own registers: AVX-512 with L = 8, AVX2 with
// L = 4, baseline SSE2 with L = 2 (its 16 registers cannot hold the AVX2 tile, which spills and
// runs 5 times slower there).
template <class V>
__attribute__((always_inline)) inline void multiply_tiles(int m, int k, int w, const double* A, int lda,
                                                          const double* B, int ldb, double* C, int ldc) {
  constexpr int L = sizeof(V) / sizeof(double), R = 2 * L;
  int j = 0;
  for (; j + 4 <= k; j += 4) {
    int i = 0;
    for (; i + R <= m; i += R) {
      V c00 = {}, c01 = {}, c02 = {}, c03 = {}, c10 = {}, c11 = {}, c12 = {}, c13 = {};
      const double* a = A + i;
      const double* b = B + j;
      for (int t = 0; t < w; ++t, a += lda, b += ldb) {
        V a0, a1;
        __builtin_memcpy(&a0, a, sizeof(V)), __builtin_memcpy(&a1, a + L, sizeof(V));
        c00 += a0 * b[0], c10 += a1 * b[0];
        c01 += a0 * b[1], c11 += a1 * b[1];
        c02 += a0 * b[2], c12 += a1 * b[2];
        c03 += a0 * b[3], c13 += a1 * b[3];
      }
      double* c = C + i + static_cast<long>(j) * ldc;
      const V out[8] = {c00, c10, c01, c11, c02, c12, c03, c13};
      for (int q = 0; q < 4; ++q, c += ldc)
        __builtin_memcpy(c, &out[2 * q], sizeof(V)), __builtin_memcpy(c + L, &out[2 * q + 1], sizeof(V));
    }
    for (; i < m; ++i) {
      double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
      for (int t = 0; t < w; ++t) {
        const double x = A[i + static_cast<long>(t) * lda];
        const double* b = B + j + static_cast<long>(t) * ldb;
        s0 += x * b[0], s1 += x * b[1], s2 += x * b[2], s3 += x * b[3];
      }
      double* c = C + i + static_cast<long>(j) * ldc;
      c[0] = s0, c[ldc] = s1, c[2 * ldc] = s2, c[3 * ldc] = s3;
    }
  }
  for (; j < k; ++j) {
    double* c = C + static_cast<long>(j) * ldc;
    std::fill(c, c + m, 0.0);
    for (int t = 0; t < w; ++t) {
      const double* a = A + static_cast<long>(t) * lda;
      const double b = B[j + static_cast<long>(t) * ldb];
      for (int i = 0; i < m; ++i) c[i] += a[i] * b;
    }
  }
}

typedef double v2d __attribute__((vector_size(16)));
using MultiplyFn = void (*)(int, int, int, const double*, int, const double*, int, double*, int);

void multiply_sse2(int m, int k, int w, const double* A, int lda, const double* B, int ldb, double* C, int ldc) {
  multiply_tiles<v2d>(m, k, w, A, lda, B, ldb, C, ldc);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
typedef double v8d __attribute__((vector_size(64)));
__attribute__((target("arch=x86-64-v3"))) void multiply_avx2(int m, int k, int w, const double* A, int lda,
                                                               const double* B, int ldb, double* C, int ldc) {
  multiply_tiles<v4d>(m, k, w, A, lda, B, ldb, C, ldc);
}
__attribute__((target("arch=x86-64-v4"))) void multiply_avx512(int m, int k, int w, const double* A, int lda,
                                                                 const double* B, int ldb, double* C, int ldc) {
  multiply_tiles<v8d>(m, k, w, A, lda, B, ldb, C, ldc);
}
// The CPU's best, or at most what the environment variable ROMOPT_KKT_KERNEL names (baseline,
// avx2 or avx512), for tests and comparisons.
MultiplyFn pick_multiply() {
  __builtin_cpu_init();
  const bool v4 = __builtin_cpu_supports("x86-64-v4"), v3 = __builtin_cpu_supports("x86-64-v3");
  const char* cap = std::getenv("ROMOPT_KKT_KERNEL");
  const std::string wanted = cap ? cap : "";
  if (wanted == "baseline") return multiply_sse2;
  if (wanted == "avx2") return v3 ? multiply_avx2 : multiply_sse2;
  if (!wanted.empty() && wanted != "avx512")
    std::fprintf(stderr, "romopt block LDL: ROMOPT_KKT_KERNEL=%s is not baseline, avx2 or avx512; ignored\n", cap);
  return v4 ? multiply_avx512 : v3 ? multiply_avx2 : multiply_sse2;
}
#else
MultiplyFn pick_multiply() { return multiply_sse2; }
#endif

void multiply_nt(int m, int k, int w, const double* A, int lda, const double* B, int ldb, double* C, int ldc) {
  static const MultiplyFn f = pick_multiply();
  f(m, k, w, A, lda, B, ldb, C, ldc);
}

// The regularized inverse of a 1 × 1 pivot; counts it in info.
double invert_single(double v, bool dual, double pivtol, double delta, FactorInfo& info) {
  if (!(std::abs(v) >= pivtol)) v = dual ? -delta : delta, ++info.regularized;
  info.negative += v < 0;
  return 1.0 / v;
}

// The regularized inverse [i00 i01; i01 i11] of the symmetric 2 × 2 pivot [a b; b c]: eigenvalues
// l1 ≥ l2 with (cos θ, sin θ) the eigenvector of l1; below pivtol, l1 becomes +delta and l2 −delta.
void invert_pair(double a, double b, double c, double pivtol, double delta, FactorInfo& info, double& i00,
                 double& i01, double& i11) {
  const double mean = 0.5 * (a + c), half = 0.5 * (a - c), radius = std::hypot(half, b);
  double l1 = mean + radius, l2 = mean - radius;
  const double theta = radius == 0 ? 0.0 : 0.5 * std::atan2(b, half), cs = std::cos(theta), sn = std::sin(theta);
  if (!(std::abs(l1) >= pivtol)) l1 = delta, ++info.regularized;
  if (!(std::abs(l2) >= pivtol)) l2 = -delta, ++info.regularized;
  info.negative += (l1 < 0) + (l2 < 0);
  const double j1 = 1 / l1, j2 = 1 / l2;
  i00 = cs * cs * j1 + sn * sn * j2, i01 = cs * sn * (j1 - j2), i11 = sn * sn * j1 + cs * cs * j2;
}

// Factors the panel P (m × w, leading dimension m; its diagonal block's lower triangle and the
// rows below, all updates received) in place, pivot by pivot: L below each pivot, D⁻¹ into dinv
// (two per position), and L·D of the rows below the panel's columns into W ((m − w) × w).
ROMOPT_KERNEL void factor_panel(int m, int w, double* P, double* W, const int* pivot, double* dinv, double pivtol,
                                double delta, FactorInfo& info) {
  const int mw = m - w;
  double u0[layout::kWidthLimit], u1[layout::kWidthLimit];  // the pivot columns' diagonal-block entries, unscaled
  for (int j = 0; j < w;) {
    const bool pair = pivot[j] == layout::kPairFirst;
    double* p0 = P + static_cast<long>(j) * m;
    double* p1 = p0 + m;
    if (!pair) {
      const double d = invert_single(p0[j], pivot[j] == layout::kDualSingle, pivtol, delta, info);
      dinv[2 * j] = d, dinv[2 * j + 1] = 0;
      double* wj = W + static_cast<long>(j) * mw;
      for (int i = 0; i < mw; ++i) wj[i] = p0[w + i];
      for (int i = j + 1; i < w; ++i) u0[i] = p0[i];
      for (int i = j + 1; i < m; ++i) p0[i] *= d;
      for (int c = j + 1; c < w; ++c) {
        double* pc = P + static_cast<long>(c) * m;
        const double f0 = u0[c];
        for (int i = c; i < m; ++i) pc[i] -= p0[i] * f0;
      }
      j += 1;
    } else {
      double i00, i01, i11;
      invert_pair(p0[j], p0[j + 1], p1[j + 1], pivtol, delta, info, i00, i01, i11);
      dinv[2 * j] = i00, dinv[2 * j + 1] = i01, dinv[2 * j + 2] = i11, dinv[2 * j + 3] = 0;
      double* wj = W + static_cast<long>(j) * mw;
      for (int i = 0; i < mw; ++i) wj[i] = p0[w + i], wj[mw + i] = p1[w + i];
      for (int i = j + 2; i < w; ++i) u0[i] = p0[i], u1[i] = p1[i];
      p0[j + 1] = 0;  // L is the identity inside the pivot
      for (int i = j + 2; i < m; ++i) {
        const double x = p0[i], y = p1[i];
        p0[i] = x * i00 + y * i01, p1[i] = x * i01 + y * i11;
      }
      for (int c = j + 2; c < w; ++c) {
        double* pc = P + static_cast<long>(c) * m;
        const double f0 = u0[c], f1 = u1[c];
        for (int i = c; i < m; ++i) pc[i] -= p0[i] * f0 + p1[i] * f1;
      }
      j += 2;
    }
  }
}

// b ← K̃⁻¹ b with the factor (work: 2n doubles).
ROMOPT_KERNEL void apply_inverse(const int* sym, const double* f, double* b, double* work) {
  const Offsets L(sym);
  const int n = L.n, ns = L.ns;
  const int *perm = sym + L.perm, *pivot = sym + L.pivot, *start = sym + L.start, *rp = sym + L.rp,
            *rows = sym + L.rows, *lx = sym + L.lx;
  const double* Lx = f;
  const double* dinv = f + L.f_dinv();
  double* x = work;
  double* tmp = work + n;
  for (int p = 0; p < n; ++p) x[p] = b[perm[p]];
  for (int s = 0; s < ns; ++s) {  // L y = x
    const int c0 = start[s], w = start[s + 1] - c0, m = rp[s + 1] - rp[s], mw = m - w;
    const double* P = Lx + lx[s];
    const int* below = rows + rp[s] + w;
    double* xs = x + c0;
    for (int j = 0; j < w; ++j) {
      const double xj = xs[j];
      const double* pj = P + static_cast<long>(j) * m;
      for (int i = j + 1; i < w; ++i) xs[i] -= pj[i] * xj;
    }
    if (mw == 0) continue;
    std::fill(tmp, tmp + mw, 0.0);
    for (int j = 0; j < w; ++j) {
      const double xj = xs[j];
      const double* pj = P + static_cast<long>(j) * m + w;
      for (int i = 0; i < mw; ++i) tmp[i] += pj[i] * xj;
    }
    for (int i = 0; i < mw; ++i) x[below[i]] -= tmp[i];
  }
  for (int p = 0; p < n; ++p) {  // D
    if (pivot[p] == layout::kPairFirst) {
      const double u = x[p], v = x[p + 1];
      x[p] = dinv[2 * p] * u + dinv[2 * p + 1] * v, x[p + 1] = dinv[2 * p + 1] * u + dinv[2 * p + 2] * v;
      ++p;
    } else {
      x[p] *= dinv[2 * p];
    }
  }
  for (int s = ns - 1; s >= 0; --s) {  // Lᵀ z = y
    const int c0 = start[s], w = start[s + 1] - c0, m = rp[s + 1] - rp[s], mw = m - w;
    const double* P = Lx + lx[s];
    const int* below = rows + rp[s] + w;
    double* xs = x + c0;
    for (int i = 0; i < mw; ++i) tmp[i] = x[below[i]];
    for (int j = w - 1; j >= 0; --j) {
      const double* pj = P + static_cast<long>(j) * m;
      xs[j] -= dot(pj + j + 1, xs + j + 1, w - j - 1) + dot(pj + w, tmp, mw);
    }
  }
  for (int p = 0; p < n; ++p) b[perm[p]] = x[p];
}

// r ← r − K x with the copy of the matrix in the factor.
void subtract_matrix_product(const int* sym, const double* f, const double* x, double* r) {
  const Offsets L(sym);
  const int *row = sym + L.row, *col = sym + L.col;
  const double* M = f + L.f_matrix();
  for (int k = 0; k < L.nz; ++k) {
    const int i = row[k], j = col[k];
    r[i] -= M[k] * x[j];
    if (i != j) r[j] -= M[k] * x[i];
  }
}

}  // namespace

FactorInfo factor(const int* sym, const double* a, double* f, double pivtol, double delta) {
  const Offsets L(sym);
  const int ns = L.ns;
  const int *pivot = sym + L.pivot, *super_of = sym + L.super_of, *start = sym + L.start, *rp = sym + L.rp,
            *rows = sym + L.rows, *lx = sym + L.lx, *wx = sym + L.wx, *slot = sym + L.slot;
  double* Lx = f;
  double* Wx = f + L.f_wx();
  double* dinv = f + L.f_dinv();
  double* M = f + L.f_matrix();
  std::fill(Lx, Lx + L.nlx, 0.0);
  for (int k = 0; k < L.nz; ++k) Lx[slot[k]] += a[k], M[k] = a[k];
  const int max_rows = sym[layout::kMaxRows], max_width = sym[layout::kMaxWidth];
  thread_local std::vector<int> map, head, next, pos, rel;
  thread_local std::vector<double> C;
  map.resize(L.n), head.assign(ns, -1), next.assign(ns, -1), pos.assign(ns, 0), rel.resize(max_rows);
  C.resize(static_cast<std::size_t>(max_rows) * max_width);
  FactorInfo info;
  for (int s = 0; s < ns; ++s) {
    const int c0 = start[s], c1 = start[s + 1], w = c1 - c0, m = rp[s + 1] - rp[s];
    const int* rs = rows + rp[s];
    double* P = Lx + lx[s];
    for (int i = 0; i < m; ++i) map[rs[i]] = i;
    for (int d = head[s]; d >= 0;) {
      const int after = next[d];
      const int* rd = rows + rp[d];
      const int md = rp[d + 1] - rp[d], wd = start[d + 1] - start[d], p1 = pos[d];
      int p2 = p1;
      while (p2 < md && rd[p2] < c1) ++p2;
      const int mc = md - p1, k = p2 - p1;
      multiply_nt(mc, k, wd, Lx + lx[d] + p1, md, Wx + wx[d] + (p1 - wd), md - wd, C.data(), mc);
      for (int i = 0; i < mc; ++i) rel[i] = map[rd[p1 + i]];
      for (int j = 0; j < k; ++j) {
        double* pc = P + static_cast<long>(rel[j]) * m;
        const double* cj = C.data() + static_cast<long>(j) * mc;
        for (int i = j; i < mc; ++i) pc[rel[i]] -= cj[i];
      }
      pos[d] = p2;
      if (p2 < md) {
        const int t = super_of[rd[p2]];
        next[d] = head[t], head[t] = d;
      }
      d = after;
    }
    factor_panel(m, w, P, Wx + wx[s], pivot + c0, dinv + 2 * static_cast<long>(c0), pivtol, delta, info);
    if (w < m) {
      const int t = super_of[rs[w]];
      pos[s] = w, next[s] = head[t], head[t] = s;
    }
  }
  return info;
}

double residual_ratio(const int* sym, const double* f, const double* b, const double* x, double* work) {
  const int n = sym[layout::kN];
  std::copy(b, b + n, work);
  subtract_matrix_product(sym, f, x, work);
  double rn = 0, bn = 0, xn = 0;
  for (int i = 0; i < n; ++i) {
    rn = std::max(rn, std::abs(work[i]));
    bn = std::max(bn, std::abs(b[i]));
    xn = std::max(xn, std::abs(x[i]));
  }
  return rn / std::max(bn + xn, 1e-300);
}

void solve(const int* sym, const double* f, double* b, double* work, int refinement_steps) {
  const int n = sym[layout::kN];
  if (refinement_steps <= 0) return apply_inverse(sym, f, b, work);
  double* rhs = work + 2 * static_cast<std::size_t>(n);
  double* r = rhs + n;
  std::copy(b, b + n, rhs);
  apply_inverse(sym, f, b, work);
  for (int step = 0; step < refinement_steps; ++step) {
    std::copy(rhs, rhs + n, r);
    subtract_matrix_product(sym, f, b, r);
    apply_inverse(sym, f, r, work);
    for (int i = 0; i < n; ++i) b[i] += r[i];
  }
}

}  // namespace romopt::plugins::ipopt::kkt
