// The block LDLᵀ (block_ldl.h) behind HSL MA27's calling convention, so that Debian's Ipopt 3.11
// can use it as its linear solver without being rebuilt.
//
// How Ipopt finds it: with `linear_solver ma27` and no MA27 compiled in, Ipopt dlopen()s
// "libhsl.so" and looks up ma27id/ad/bd/cd. This library's SONAME is libhsl.so. The ipopt
// plugin loads it by its full path before the solve (`kkt_solver: "block_ldl"`), so that
// dlopen("libhsl.so") finds the library already loaded.
//
// How it keeps its state: MA27 keeps everything in workspaces that the caller owns, and so does
// this library.
// - The analysis (block_ldl's int array) goes into IW on the first factorization, when the
//   values that choose the pairing are known. Ipopt keeps IW from one factorization to the next.
// - The factor goes into A after the NZ matrix values that Ipopt writes before each
//   factorization (at a 2 MiB boundary, for huge pages: factor_offset()).
// - The sizes asked for in MA27AD are estimates from n and nz (block_ldl.h). A workspace that
//   turns out too small gets MA27's IFLAG −3 or −4 with the size needed, and Ipopt grows it and
//   calls again (with new workspaces: the analysis runs again).
//
// When the fixed pivots are not accurate enough: after each factorization, a fixed test
// right-hand side is solved, and either the solve or one refinement step after it must reach a
// residual ratio of kAccuracy, or the step must cut it tenfold (then Ipopt's own
// refinement finishes the job; a factorization whose refinement stalls cannot be refined).
// Otherwise:
// 1. the analysis is made again from this matrix's values with the scaled pairing
//    (block_ldl.h, Pairing::kScaled), and the matrix is factored and tested again. The new
//    analysis stays in IW for the next factorizations of this analysis' life (IKEEP(2) records
//    the rule, for an analysis that has to run again in a grown IW); when one of them fails, the
//    analysis is made again from its values, once. Counted: romopt_kkt_reanalyses().
// 2. If that fails too, this matrix is factored by MUMPS (Ipopt's own solver, called as Ipopt
//    calls it), and its inertia and solves come from MUMPS until the next factorization. The
//    fall-backs are counted (romopt_kkt_fallbacks()).
// Each analysis from MA27AD (each Ipopt solve, unless the structure is reused) begins with the
// largest-entry pairing, so a factorization that passes the test with it is computed exactly as
// before the second rule existed, and so is every solve that never fails the test.
//
// Which rows are primal comes from romopt_kkt_set_layout(), called by the plugin before each solve.
// Ipopt orders its augmented system as x, s, then the equality and inequality multipliers.
// Ipopt solves one problem at a time per process (the plugin's solve mutex), so one global is
// enough.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <vector>

#include <dmumps_c.h>
#include <sys/mman.h>

#include "block_ldl.h"

namespace kkt = romopt::plugins::ipopt::kkt;

namespace {

int g_dim = -1, g_primal = -1;
long g_reanalyses = 0;
// Pivots below this magnitude become ±kDelta (block_ldl.h); Ipopt's refinement absorbs the change.
constexpr double kPivtol = 1e-12, kDelta = 1e-8;
// Steps of refinement inside each solve, on top of Ipopt's own (at least one per solve, to a
// residual ratio of 1e-10). The up-looking factorization needed one: without it, the five-link's R2
// cold solve took 27 iterations instead of 23. The supernodal one does not (the same 17/12
// iterations, and 570 against 569 over an 18-task grid), and it costs a solve and a product.
constexpr int kRefinementSteps = 0;
// The accuracy test (see the top): a residual ratio of kAccuracy, or a refinement step that cuts
// it kConvergence-fold. A step that cuts it tenfold leaves Ipopt's refinement (up to ten steps)
// more than enough room; the hundredfold of the first version sent 19 of the grid's 651
// factorizations to MUMPS (at 10–30 ms each, against 1 ms), for contractions of 0.011–0.05.
constexpr double kAccuracy = 1e-10, kConvergence = 1e-1;
// IW's two slots after the analysis: whether the current factorization is MUMPS's, and where in A
// the factor begins.
constexpr int kUsesMumps = 0, kUsesBlockLdl = 1;
constexpr std::size_t kSlots = 2;

// Where in A (of la doubles, the matrix values first) the factor goes: at the first 2 MiB boundary
// after the values when A has room for it (Ipopt gives ma27_la_init_factor = 5 times what MA27AD
// asks for), else right after them. On the first factorization of an analysis, the aligned part
// is given to the kernel as a candidate for transparent huge pages (madvise): the factor is a few
// MB written for the first time, and a first-touch fault per 4 KiB page costs about 9 µs on the
// VMs this runs on (page faults were a tenth of a five-link solve, docs/notes/2026-12-trajopt.md).
constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
std::size_t factor_offset(const double* a, std::size_t nz, std::size_t la, std::size_t need) {
  const auto begin = reinterpret_cast<std::uintptr_t>(a + nz);
  const std::uintptr_t aligned = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::size_t offset = nz + (aligned - begin) / sizeof(double);
  return offset + need <= la ? offset : nz;
}
void advise_huge_pages(double* p, std::size_t count) {
  const auto begin = reinterpret_cast<std::uintptr_t>(p), end = begin + count * sizeof(double);
  const std::uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1), last = end & ~(kHugePage - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);  // a hint: errors ignored
}

// MUMPS for the fall-back, analysed once per pattern (one solve at a time: see above).
struct Mumps {
  DMUMPS_STRUC_C id{};
  bool initialized = false;
  int n = -1, nz = -1, checksum = -1;
  long fallbacks = 0;

  ~Mumps() {
    if (!initialized) return;
    id.job = -2;
    dmumps_c(&id);
  }
  // Factors the n × n matrix (1-based triplets, values a); returns false on failure.
  bool factor(int n_, int nz_, const int* irn, const int* icn, double* a, int sum, int& negative) {
    if (!initialized) {
      id.job = -1, id.par = 1, id.sym = 2, id.comm_fortran = -987654;
      dmumps_c(&id);
      initialized = true;
    }
    // Ipopt 3.11's MUMPS settings (silent; permuting, ordering and scaling automatic; pivtol 1e-6).
    id.icntl[0] = id.icntl[1] = id.icntl[2] = -1, id.icntl[3] = 0;
    id.icntl[5] = 7, id.icntl[6] = 7, id.icntl[7] = 77, id.icntl[9] = 0, id.icntl[12] = 1;
    if (id.icntl[13] < 100) id.icntl[13] = 100;
    id.cntl[0] = 1e-6;
    id.n = n_, id.nz = nz_, id.irn = const_cast<int*>(irn), id.jcn = const_cast<int*>(icn), id.a = a;
    if (n_ != n || nz_ != nz || sum != checksum) {
      id.job = 1;
      dmumps_c(&id);
      if (id.infog[0] < 0) return false;
      n = n_, nz = nz_, checksum = sum;
    }
    for (int attempt = 0; attempt < 4; ++attempt) {
      id.job = 2;
      dmumps_c(&id);
      if (id.infog[0] != -8 && id.infog[0] != -9) break;
      id.icntl[13] *= 2;  // MUMPS ran out of workspace: give it more, as Ipopt does
    }
    if (id.infog[0] < 0) return false;
    negative = id.infog[11];
    ++fallbacks;
    return true;
  }
  void solve(double* rhs) {
    id.rhs = rhs, id.nrhs = 1, id.lrhs = n, id.job = 3;
    dmumps_c(&id);
  }
};
Mumps& mumps() {
  static Mumps m;
  return m;
}

bool layout_for(int n, std::vector<char>& is_dual) {
  if (n != g_dim || g_primal < 0 || g_primal > n) {
    std::fprintf(stderr,
                 "romopt block LDL (as MA27): a %d-row system, but the layout given is %d rows with %d primal; "
                 "use it through the ipopt plugin's kkt_solver option\n",
                 n, g_dim, g_primal);
    return false;
  }
  is_dual.assign(n, 0);
  for (int i = g_primal; i < n; ++i) is_dual[i] = 1;
  return true;
}

}  // namespace

#define ROMOPT_EXPORT extern "C" __attribute__((visibility("default")))

/// The layout of the next solve's augmented system: dim rows, the first n_primal of them primal.
ROMOPT_EXPORT void romopt_kkt_set_layout(int dim, int n_primal) { g_dim = dim, g_primal = n_primal; }

/// How many factorizations fell back to MUMPS in this process.
ROMOPT_EXPORT long romopt_kkt_fallbacks() { return mumps().fallbacks; }

/// How many analyses were made again, with the scaled pairing, after an inaccurate factorization.
ROMOPT_EXPORT long romopt_kkt_reanalyses() { return g_reanalyses; }

ROMOPT_EXPORT void ma27id_(int* icntl, double* cntl) {
  std::memset(icntl, 0, 30 * sizeof(int));
  std::memset(cntl, 0, 5 * sizeof(double));
  icntl[0] = icntl[1] = 6;  // MA27's message streams (unused here)
  cntl[0] = 0.1;            // MA27's default pivot threshold (fixed pivots here: unused)
}

ROMOPT_EXPORT void ma27ad_(int* n, int* nz, const int* irn, const int* icn, int* /*iw*/, int* /*liw*/, int* ikeep,
                           int* /*iw1*/, int* nsteps, int* iflag, int* /*icntl*/, double* /*cntl*/, int* info,
                           double* ops) {
  std::memset(info, 0, 20 * sizeof(int));
  *ops = 0;
  *nsteps = 1;
  std::vector<char> is_dual;
  if (!layout_for(*n, is_dual)) {
    *iflag = info[0] = -1;
    return;
  }
  for (int k = 0; k < *nz; ++k)
    if (irn[k] < 1 || irn[k] > *n || icn[k] < 1 || icn[k] > *n) {
      std::fprintf(stderr, "romopt block LDL (as MA27): entry %d (%d, %d) is outside the %d-row matrix\n", k, irn[k],
                   icn[k], *n);
      *iflag = info[0] = 1;  // MA27: an index out of range
      return;
    }
  // The analysis needs the first matrix's values (they choose the pairing), so it runs in the first
  // MA27BD. The sizes here are estimates, which Ipopt multiplies by ma27_la_init_factor and
  // ma27_liw_init_factor (5 by default); a workspace that still turns out too small gets IFLAG −3
  // or −4 from MA27BD with the size needed, and Ipopt grows it and calls again.
  info[4] = static_cast<int>(std::min<long>(std::numeric_limits<int>::max() / 8, kkt::estimate_factor_size(*n, *nz) +
                                                                                    static_cast<long>(*nz) + 6L * *n));
  info[5] = static_cast<int>(std::min<long>(std::numeric_limits<int>::max() / 8, kkt::estimate_analysis_size(*n, *nz) + kSlots));
  std::memset(ikeep, 0, 3 * static_cast<std::size_t>(*n) * sizeof(int));
  *iflag = 0;
}

ROMOPT_EXPORT void ma27bd_(int* n, int* nz, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw,
                           int* ikeep, int* /*nsteps*/, int* maxfrt, int* /*iw1*/, int* /*icntl*/,
                           double* /*cntl*/, int* info) {
  std::memset(info, 0, 20 * sizeof(int));
  // IKEEP(1) = 1 once IW holds the analysis (MA27AD zeroes IKEEP; Ipopt keeps it for the solve),
  // and IKEEP(2) is the pairing rule the next analysis uses (see the top).
  // The header check also catches an IW that Ipopt has since reallocated.
  constexpr int kHeaderInts = 8;
  std::vector<char> is_dual;
  // The analysis into IW with ikeep[1]'s pairing, from these values; false (and INFO set) on failure.
  const auto analyse_into_iw = [&]() {
    ikeep[0] = 0;
    if (is_dual.empty() && !layout_for(*n, is_dual)) {
      info[0] = -1;
      return false;
    }
    try {
      thread_local std::vector<int> sym;  // kept: its pages are touched once per process
      kkt::analyze(*n, *nz, irn, icn, a, is_dual, sym, static_cast<kkt::Pairing>(ikeep[1]));
      if (sym.size() + kSlots > static_cast<std::size_t>(*liw)) {
        info[0] = -3, info[1] = static_cast<int>(sym.size() + kSlots);
        return false;
      }
      std::memcpy(iw, sym.data(), sym.size() * sizeof(int));
      ikeep[0] = 1;
      return true;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "romopt block LDL (as MA27): %s\n", e.what());
      info[0] = -1;
      return false;
    }
  };
  bool fresh = false;
  if (ikeep[0] != 1 || *liw < kHeaderInts || !kkt::matches(iw, *n, *nz, irn, icn)) {
    if (!analyse_into_iw()) return;
    fresh = true;
  }
  // Factors with the analysis in IW and runs the accuracy test; false (and INFO set) when A is too small.
  kkt::FactorInfo fi;
  std::size_t analysis = 0, factor = 0;
  bool accurate = false;
  const auto factor_and_test = [&]() {
    analysis = kkt::analysis_size(iw), factor = kkt::factor_size(iw);
    if (analysis + kSlots > static_cast<std::size_t>(*liw)) {
      info[0] = -3, info[1] = static_cast<int>(analysis + kSlots);
      return false;
    }
    // A: the matrix (nz), the factor, and room for the accuracy test (the test right-hand side and
    // its solution, and the solve's workspace).
    const std::size_t after_values = factor + 2 * static_cast<std::size_t>(*n) + kkt::solve_workspace(iw);
    if (*nz + after_values > static_cast<std::size_t>(*la)) {
      info[0] = -4, info[1] = static_cast<int>(*nz + after_values);
      return false;
    }
    const std::size_t offset = factor_offset(a, *nz, *la, after_values);
    iw[analysis + 1] = static_cast<int>(offset);
    double* f = a + offset;
    if (fresh) advise_huge_pages(f, after_values);
    fi = kkt::factor(iw, a, f, kPivtol, kDelta);
    double* b = f + factor;
    double* x = b + *n;
    double* work = x + *n;
    for (int i = 0; i < *n; ++i) b[i] = 1.0 + 0.5 * std::sin(1.3 * i);  // a fixed, dense test vector
    std::copy(b, b + *n, x);
    kkt::solve(iw, f, x, work);
    const double before = kkt::residual_ratio(iw, f, b, x, work);
    double after = before;
    if (before > kAccuracy) {
      kkt::solve(iw, f, work, work + *n);  // work held b − K x: one refinement step
      for (int i = 0; i < *n; ++i) x[i] += work[i];
      after = kkt::residual_ratio(iw, f, b, x, work);
    }
    accurate = after <= kAccuracy || after <= kConvergence * before;
    return true;
  };
  if (!factor_and_test()) return;
  // Inaccurate: the analysis again, with the scaled pairing from these values (unless it was just
  // made so), and the factorization again. The new analysis stays for the next factorizations.
  if (!accurate && !(fresh && kkt::pairing_of(iw) == kkt::Pairing::kScaled)) {
    ikeep[1] = static_cast<int>(kkt::Pairing::kScaled);
    ++g_reanalyses;
    if (!analyse_into_iw()) return;
    fresh = true;
    if (!factor_and_test()) return;
  }
  iw[analysis] = kUsesBlockLdl;
  if (!accurate) {
    int negative = 0;
    if (!mumps().factor(*n, *nz, irn, icn, a, /*the analysis header's checksum*/ iw[6], negative)) {
      info[0] = -5;  // singular (MA27's IFLAG −5): Ipopt perturbs the system
      return;
    }
    iw[analysis] = kUsesMumps;
    fi.negative = negative;
  }
  *maxfrt = static_cast<int>(kkt::solve_workspace(iw));
  info[14] = fi.negative;  // MA27's INFO(15): negative eigenvalues
}

ROMOPT_EXPORT void ma27cd_(int* /*n*/, double* a, int* /*la*/, int* iw, int* /*liw*/, double* w, int* /*maxfrt*/,
                           double* rhs, int* /*iw1*/, int* /*nsteps*/, int* /*icntl*/, double* /*cntl*/) {
  const std::size_t analysis = kkt::analysis_size(iw);
  if (iw[analysis] == kUsesMumps) return mumps().solve(rhs);
  kkt::solve(iw, a + iw[analysis + 1], rhs, w, kRefinementSteps);
}

// The names without the Fortran underscore, for loaders that look those up.
ROMOPT_EXPORT void ma27id(int* icntl, double* cntl) { ma27id_(icntl, cntl); }
ROMOPT_EXPORT void ma27ad(int* n, int* nz, const int* irn, const int* icn, int* iw, int* liw, int* ikeep, int* iw1,
                          int* nsteps, int* iflag, int* icntl, double* cntl, int* info, double* ops) {
  ma27ad_(n, nz, irn, icn, iw, liw, ikeep, iw1, nsteps, iflag, icntl, cntl, info, ops);
}
ROMOPT_EXPORT void ma27bd(int* n, int* nz, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw,
                          int* ikeep, int* nsteps, int* maxfrt, int* iw1, int* icntl, double* cntl, int* info) {
  ma27bd_(n, nz, irn, icn, a, la, iw, liw, ikeep, nsteps, maxfrt, iw1, icntl, cntl, info);
}
ROMOPT_EXPORT void ma27cd(int* n, double* a, int* la, int* iw, int* liw, double* w, int* maxfrt, double* rhs,
                          int* iw1, int* nsteps, int* icntl, double* cntl) {
  ma27cd_(n, a, la, iw, liw, w, maxfrt, rhs, iw1, nsteps, icntl, cntl);
}
