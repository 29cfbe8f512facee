#include "block_ldl.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

extern "C" {
#include <suitesparse/camd.h>
}

namespace romopt::plugins::ipopt::kkt {

namespace {

using Block = std::array<double, 4>;  // row-major 2 × 2

// The analysis array: a header, then the arrays at the offsets of Layout.
constexpr int kMagic = 0x524C444C;  // "RLDL"
enum Header { kMagicAt, kN, kNz, kNodes, kUpperBlocks, kLBlocks, kChecksum, kSize, kHeader };
constexpr int kPrimalSingle = -1, kDualSingle = -2;  // second[] of a 1 × 1 node

struct Layout {
  int n, nz, nc, nub, nl;
  std::size_t first, second, up, ui, slot, parent, lp, li, size;
  explicit Layout(const int* h) : Layout(h[kN], h[kNz], h[kNodes], h[kUpperBlocks], h[kLBlocks]) {}
  Layout(int n_, int nz_, int nc_, int nub_, int nl_) : n(n_), nz(nz_), nc(nc_), nub(nub_), nl(nl_) {
    first = kHeader;
    second = first + nc;
    up = second + nc;
    ui = up + nc + 1;
    slot = ui + nub;
    parent = slot + nz;
    lp = parent + nc;
    li = lp + nc + 1;
    size = li + nl;
  }
};

int checksum(int nz, const int* irn, const int* icn) {
  std::uint32_t h = 2166136261u;
  for (int k = 0; k < nz; ++k) {
    h = (h ^ static_cast<std::uint32_t>(irn[k])) * 16777619u;
    h = (h ^ static_cast<std::uint32_t>(icn[k])) * 16777619u;
  }
  return static_cast<int>(h & 0x7fffffffu);
}

// y −= L·x for 2 × 2 blocks.
inline void subtract_product(Block& y, const Block& L, const Block& x) {
  y[0] -= L[0] * x[0] + L[1] * x[2];
  y[1] -= L[0] * x[1] + L[1] * x[3];
  y[2] -= L[2] * x[0] + L[3] * x[2];
  y[3] -= L[2] * x[1] + L[3] * x[3];
}

// The regularized inverse of a pivot (1 × 1: d[0]); adds its negative eigenvalues to info.
void invert(const Block& d, int kind, double pivtol, double delta, Block& inv, FactorInfo& info) {
  if (kind < 0) {
    double v = d[0];
    if (!(std::abs(v) >= pivtol)) v = kind == kDualSingle ? -delta : delta, ++info.regularized;
    info.negative += v < 0;
    inv = {1.0 / v, 0, 0, 0};
    return;
  }
  // Symmetric 2 × 2: eigenvalues l1 ≥ l2, (cos θ, sin θ) the eigenvector of l1.
  const double a = d[0], b = 0.5 * (d[1] + d[2]), c = d[3];
  const double mean = 0.5 * (a + c), half = 0.5 * (a - c), radius = std::hypot(half, b);
  double l1 = mean + radius, l2 = mean - radius;
  const double theta = radius == 0 ? 0.0 : 0.5 * std::atan2(b, half), cs = std::cos(theta), sn = std::sin(theta);
  if (!(std::abs(l1) >= pivtol)) l1 = delta, ++info.regularized;
  if (!(std::abs(l2) >= pivtol)) l2 = -delta, ++info.regularized;
  info.negative += (l1 < 0) + (l2 < 0);
  const double i1 = 1 / l1, i2 = 1 / l2, off = cs * sn * (i1 - i2);
  inv = {cs * cs * i1 + sn * sn * i2, off, off, sn * sn * i1 + cs * cs * i2};
}

}  // namespace

std::vector<int> analyze(int n, int nz, const int* irn, const int* icn, const double* a,
                         const std::vector<char>& is_dual) {
  if (static_cast<int>(is_dual.size()) != n) throw std::runtime_error("block LDL: is_dual has the wrong size");
  std::vector<int> r(nz), c(nz);
  for (int k = 0; k < nz; ++k) {
    r[k] = irn[k] - 1, c[k] = icn[k] - 1;
    if (r[k] < 0 || r[k] >= n || c[k] < 0 || c[k] >= n)
      throw std::runtime_error("block LDL: entry " + std::to_string(k) + " (" + std::to_string(irn[k]) + ", " +
                               std::to_string(icn[k]) + ") is outside the " + std::to_string(n) + "-row matrix");
  }
  // The symmetric graph without the diagonal, as CSR (nbp, nbi) with |value| (nbv).
  std::vector<int> nbp(n + 1, 0);
  for (int k = 0; k < nz; ++k)
    if (r[k] != c[k]) ++nbp[r[k] + 1], ++nbp[c[k] + 1];
  for (int i = 0; i < n; ++i) nbp[i + 1] += nbp[i];
  std::vector<int> nbi(nbp[n]), fill = nbp;
  std::vector<double> nbv(nbp[n]);
  for (int k = 0; k < nz; ++k)
    if (r[k] != c[k]) {
      const double v = a ? std::abs(a[k]) : 1.0;
      nbi[fill[r[k]]] = c[k], nbv[fill[r[k]]++] = v;
      nbi[fill[c[k]]] = r[k], nbv[fill[c[k]]++] = v;
    }
  // Pairing: each dual with its largest unpaired primal neighbour, fewest primal neighbours first.
  std::vector<int> duals, primal_degree(n, 0), mate(n, -1);
  for (int i = 0; i < n; ++i) {
    if (!is_dual[i]) continue;
    duals.push_back(i);
    for (int q = nbp[i]; q < nbp[i + 1]; ++q) primal_degree[i] += !is_dual[nbi[q]];
  }
  std::stable_sort(duals.begin(), duals.end(), [&](int x, int y) { return primal_degree[x] < primal_degree[y]; });
  for (int d : duals) {
    int best = -1;
    double best_value = 0;
    for (int q = nbp[d]; q < nbp[d + 1]; ++q) {
      const int p = nbi[q];
      if (!is_dual[p] && mate[p] < 0 && nbv[q] > best_value) best_value = nbv[q], best = p;
    }
    if (best >= 0) mate[best] = d, mate[d] = best;
  }
  // Nodes (a pair: primal first).
  std::vector<int> node(n, -1), first, second;
  std::vector<char> position(n, 0);  // 1 for the dual of a pair
  for (int i = 0; i < n; ++i) {
    if (node[i] >= 0) continue;
    const int id = static_cast<int>(first.size());
    if (mate[i] < 0) {
      first.push_back(i), second.push_back(is_dual[i] ? kDualSingle : kPrimalSingle), node[i] = id;
    } else {
      const int p = is_dual[i] ? mate[i] : i, d = is_dual[i] ? i : mate[i];
      first.push_back(p), second.push_back(d), node[p] = node[d] = id, position[d] = 1;
    }
  }
  const int nc = static_cast<int>(first.size());
  // The nodes' graph (CSR, each neighbour once), ordered by CAMD. Unpaired duals go last (its
  // second set): eliminated before their primal neighbours, their zero diagonal would be a zero
  // pivot; last, their pivot is the Schur complement −J K⁻¹ Jᵀ.
  std::vector<int> Cp(nc + 1, 0), Ci, mark(nc, -1);
  Ci.reserve(nbp[n]);
  auto add_neighbours = [&](int t, int member) {
    for (int q = nbp[member]; q < nbp[member + 1]; ++q) {
      const int o = node[nbi[q]];
      if (o != t && mark[o] != t) mark[o] = t, Ci.push_back(o);
    }
  };
  for (int t = 0; t < nc; ++t) {
    add_neighbours(t, first[t]);
    if (second[t] >= 0) add_neighbours(t, second[t]);
    Cp[t + 1] = static_cast<int>(Ci.size());
  }
  std::vector<int> order(nc + 1), inverse(nc), set(nc, 0);
  for (int t = 0; t < nc; ++t) set[t] = second[t] == kDualSingle ? 1 : 0;
  double control[CAMD_CONTROL], info[CAMD_INFO];
  camd_defaults(control);
  if (nc > 0 && camd_order(nc, Cp.data(), Ci.data(), order.data(), control, info, set.data()) < 0)
    throw std::runtime_error("block LDL: CAMD ordering failed");
  order.resize(nc);
  for (int t = 0; t < nc; ++t) inverse[order[t]] = t;
  for (int i = 0; i < n; ++i) node[i] = inverse[node[i]];
  // Upper block pattern of the reordered nodes (diagonal blocks included, rows sorted): column j
  // holds the neighbours i ≤ j of the node eliminated j-th.
  std::vector<int> Up(nc + 1, 0), Ui;
  Ui.reserve(Ci.size() / 2 + nc);
  std::fill(mark.begin(), mark.end(), -1);
  for (int j = 0; j < nc; ++j) {
    const int t = order[j];
    const size_t begin = Ui.size();
    Ui.push_back(j), mark[j] = j;
    for (int q = Cp[t]; q < Cp[t + 1]; ++q) {
      const int i = inverse[Ci[q]];
      if (i < j && mark[i] != j) mark[i] = j, Ui.push_back(i);
    }
    std::sort(Ui.begin() + static_cast<std::ptrdiff_t>(begin), Ui.end());
    Up[j + 1] = static_cast<int>(Ui.size());
  }
  const int nub = Up[nc];
  // Elimination tree and L's column counts (row subtrees).
  std::vector<int> parent(nc, -1), count(nc, 0), flag(nc, -1);
  for (int k = 0; k < nc; ++k) {
    flag[k] = k;
    for (int p = Up[k]; p < Up[k + 1]; ++p)
      for (int i = Ui[p]; i < k && flag[i] != k; i = parent[i]) {
        if (parent[i] == -1) parent[i] = k;
        ++count[i];
        flag[i] = k;
      }
  }
  int nl = 0;
  for (int k = 0; k < nc; ++k) nl += count[k];

  const Layout L(n, nz, nc, nub, nl);
  std::vector<int> sym(L.size, 0);
  sym[kMagicAt] = kMagic, sym[kN] = n, sym[kNz] = nz, sym[kNodes] = nc, sym[kUpperBlocks] = nub, sym[kLBlocks] = nl;
  sym[kChecksum] = checksum(nz, irn, icn), sym[kSize] = static_cast<int>(L.size);
  for (int j = 0; j < nc; ++j) {
    sym[L.first + j] = first[order[j]];
    sym[L.second + j] = second[order[j]];
    sym[L.parent + j] = parent[j];
  }
  std::copy(Up.begin(), Up.end(), sym.begin() + static_cast<std::ptrdiff_t>(L.up));
  std::copy(Ui.begin(), Ui.end(), sym.begin() + static_cast<std::ptrdiff_t>(L.ui));
  for (int k = 0; k < nz; ++k) {
    int ri = r[k], ci = c[k], x = node[ri], y = node[ci];
    if (x > y) std::swap(x, y), std::swap(ri, ci);
    const int slot = static_cast<int>(std::lower_bound(Ui.begin() + Up[y], Ui.begin() + Up[y + 1], x) - Ui.begin());
    sym[L.slot + k] = 4 * slot + 2 * position[ri] + position[ci];
  }
  int* Lp = &sym[L.lp];
  for (int k = 0; k < nc; ++k) Lp[k + 1] = Lp[k] + count[k];
  return sym;
}

bool matches(const int* sym, int n, int nz, const int* irn, const int* icn) {
  return sym[kMagicAt] == kMagic && sym[kN] == n && sym[kNz] == nz && sym[kChecksum] == checksum(nz, irn, icn);
}

std::size_t analysis_size(const int* sym) { return static_cast<std::size_t>(sym[kSize]); }

std::size_t factor_size(const int* sym) {
  return 4 * (static_cast<std::size_t>(sym[kNodes]) + sym[kLBlocks] + sym[kUpperBlocks]);
}

std::size_t solve_workspace(const int* sym) { return 2 * (static_cast<std::size_t>(sym[kNodes]) + sym[kN]); }

std::size_t estimate_factor_size(int n, int nz, const int* irn, const int* icn, const std::vector<char>& is_dual) {
  return factor_size(analyze(n, nz, irn, icn, nullptr, is_dual).data());
}

FactorInfo factor(int* sym, const double* a, double* f, double pivtol, double delta) {
  const Layout L(sym);
  const int nc = L.nc;
  const int *second = sym + L.second, *Up = sym + L.up, *Ui = sym + L.ui, *slot = sym + L.slot;
  const int *parent = sym + L.parent, *Lp = sym + L.lp;
  thread_local std::vector<Block> Y;
  thread_local std::vector<int> count, flag, pattern, Li;
  Block* Dinv = reinterpret_cast<Block*>(f);
  Block* Lx = Dinv + nc;
  Block* Ux = Lx + L.nl;  // the matrix itself, in blocks: kept for solve()'s refinement
  std::fill(Ux, Ux + L.nub, Block{});
  Y.assign(nc, Block{});
  count.assign(nc, 0), flag.assign(nc, -1), pattern.resize(nc), Li.resize(L.nl);
  for (int k = 0; k < L.nz; ++k) Ux[slot[k] >> 2][slot[k] & 3] += a[k];
  for (int j = 0; j < nc; ++j)  // a pair's diagonal block holds one triangle's off-diagonal entry
    if (second[j] >= 0) {
      Block& u = Ux[Up[j + 1] - 1];
      u[1] = u[2] = u[1] + u[2];
    }
  FactorInfo info;
  for (int k = 0; k < nc; ++k) {
    // Row k of L: the sparse triangular solve L(0:k,0:k) y = A(0:k,k), in the etree's order.
    int top = nc;
    flag[k] = k;
    for (int p = Up[k]; p < Up[k + 1]; ++p) {
      int i = Ui[p];
      for (int e = 0; e < 4; ++e) Y[i][e] += Ux[p][e];
      int len = 0;
      for (; i < k && flag[i] != k; i = parent[i]) pattern[len++] = i, flag[i] = k;
      while (len > 0) pattern[--top] = pattern[--len];
    }
    Block d = Y[k];
    Y[k] = Block{};
    for (; top < nc; ++top) {
      const int i = pattern[top];
      const Block y = Y[i];
      Y[i] = Block{};
      const int end = Lp[i] + count[i];
      for (int p = Lp[i]; p < end; ++p) subtract_product(Y[Li[p]], Lx[p], y);
      const Block& D = Dinv[i];  // L(k,i) = yᵀ D_i⁻¹
      const Block l = {y[0] * D[0] + y[2] * D[2], y[0] * D[1] + y[2] * D[3], y[1] * D[0] + y[3] * D[2],
                       y[1] * D[1] + y[3] * D[3]};
      subtract_product(d, l, y);
      Li[end] = k, Lx[end] = l, ++count[i];
    }
    invert(d, second[k] >= 0 ? 0 : second[k], pivtol, delta, Dinv[k], info);
  }
  // The row indices of L are the same for every matrix of the pattern: keep them in the analysis.
  std::copy(Li.begin(), Li.end(), sym + L.li);
  return info;
}

namespace {

// b ← K̃⁻¹ b with the factor (x: 2·nc doubles of workspace).
void apply_inverse(const int* sym, const Layout& L, const double* f, double* b, double* work) {
  const int nc = L.nc;
  const int *first = sym + L.first, *second = sym + L.second, *Lp = sym + L.lp, *Li = sym + L.li;
  const Block* Dinv = reinterpret_cast<const Block*>(f);
  const Block* Lx = Dinv + nc;
  auto* x = reinterpret_cast<std::array<double, 2>*>(work);
  for (int t = 0; t < nc; ++t) x[t] = {b[first[t]], second[t] >= 0 ? b[second[t]] : 0.0};
  for (int j = 0; j < nc; ++j) {
    const auto xj = x[j];
    for (int p = Lp[j]; p < Lp[j + 1]; ++p) {
      const Block& l = Lx[p];
      auto& y = x[Li[p]];
      y[0] -= l[0] * xj[0] + l[1] * xj[1];
      y[1] -= l[2] * xj[0] + l[3] * xj[1];
    }
  }
  for (int j = 0; j < nc; ++j) {
    const Block& D = Dinv[j];
    const auto v = x[j];
    x[j] = {D[0] * v[0] + D[1] * v[1], D[2] * v[0] + D[3] * v[1]};
  }
  for (int j = nc - 1; j >= 0; --j) {
    auto s = x[j];
    for (int p = Lp[j]; p < Lp[j + 1]; ++p) {
      const Block& l = Lx[p];
      const auto& y = x[Li[p]];
      s[0] -= l[0] * y[0] + l[2] * y[1];
      s[1] -= l[1] * y[0] + l[3] * y[1];
    }
    x[j] = s;
  }
  for (int t = 0; t < nc; ++t) {
    b[first[t]] = x[t][0];
    if (second[t] >= 0) b[second[t]] = x[t][1];
  }
}

// r ← r − K x with the matrix's blocks (kept by factor()).
void subtract_matrix_product(const int* sym, const Layout& L, const double* f, const double* x, double* r) {
  const int *first = sym + L.first, *second = sym + L.second, *Up = sym + L.up, *Ui = sym + L.ui;
  const Block* Ux = reinterpret_cast<const Block*>(f) + L.nc + L.nl;
  auto value = [&](int node, int e) { return e == 0 ? x[first[node]] : (second[node] >= 0 ? x[second[node]] : 0.0); };
  auto add = [&](int node, int e, double v) {
    if (e == 0) r[first[node]] -= v;
    else if (second[node] >= 0) r[second[node]] -= v;
  };
  for (int j = 0; j < L.nc; ++j) {
    const double xj0 = value(j, 0), xj1 = value(j, 1);
    for (int p = Up[j]; p < Up[j + 1]; ++p) {
      const int i = Ui[p];
      const Block& u = Ux[p];  // rows: node i, columns: node j
      add(i, 0, u[0] * xj0 + u[1] * xj1);
      add(i, 1, u[2] * xj0 + u[3] * xj1);
      if (i == j) continue;
      const double xi0 = value(i, 0), xi1 = value(i, 1);
      add(j, 0, u[0] * xi0 + u[2] * xi1);
      add(j, 1, u[1] * xi0 + u[3] * xi1);
    }
  }
}

}  // namespace

double residual_ratio(const int* sym, const double* f, const double* b, const double* x, double* work) {
  const Layout L(sym);
  std::copy(b, b + L.n, work);
  subtract_matrix_product(sym, L, f, x, work);
  double rn = 0, bn = 0, xn = 0;
  for (int i = 0; i < L.n; ++i) {
    rn = std::max(rn, std::abs(work[i]));
    bn = std::max(bn, std::abs(b[i]));
    xn = std::max(xn, std::abs(x[i]));
  }
  return rn / std::max(bn + xn, 1e-300);
}

void solve(const int* sym, const double* f, double* b, double* work, int refinement_steps) {
  const Layout L(sym);
  if (refinement_steps <= 0) return apply_inverse(sym, L, f, b, work);
  double* rhs = work + 2 * static_cast<std::size_t>(L.nc);
  double* r = rhs + L.n;
  std::copy(b, b + L.n, rhs);
  apply_inverse(sym, L, f, b, work);
  for (int step = 0; step < refinement_steps; ++step) {
    std::copy(rhs, rhs + L.n, r);
    subtract_matrix_product(sym, L, f, b, r);
    apply_inverse(sym, L, f, r, work);
    for (int i = 0; i < L.n; ++i) b[i] += r[i];
  }
}

}  // namespace romopt::plugins::ipopt::kkt
