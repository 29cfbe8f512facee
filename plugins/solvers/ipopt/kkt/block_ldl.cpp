#include "block_ldl.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "block_ldl_layout.h"

extern "C" {
#include <suitesparse/camd.h>
}

namespace romopt::plugins::ipopt::kkt {

namespace {

constexpr int kPrimalSingle = -1, kDualSingle = -2;  // second[] of a 1 × 1 node
constexpr long kMaxWidth = layout::kWidthLimit;

int checksum(int nz, const int* irn, const int* icn) {
  std::uint32_t h = 2166136261u;
  for (int k = 0; k < nz; ++k) {
    h = (h ^ static_cast<std::uint32_t>(irn[k])) * 16777619u;
    h = (h ^ static_cast<std::uint32_t>(icn[k])) * 16777619u;
  }
  return static_cast<int>(h & 0x7fffffffu);
}

struct Supernodes {
  std::vector<int> rp, rows, parent;
};

// The matrix's graph (CSR, both directions, no diagonal) and the positions of its rows.
struct Graph {
  const std::vector<int>&p, &i, &perm, &pos_of;
};

// The rows of each supernode of the partition `start` of the positions: its own columns, then,
// sorted, the matrix's rows and its children's rows below them; and the tree of the supernodes
// (a supernode's parent holds its first row below its own columns).
void supernode_rows(int n, const std::vector<int>& start, const Graph& g, Supernodes& out) {
  const int ns = static_cast<int>(start.size()) - 1;
  out.rp.assign(ns + 1, 0), out.parent.assign(ns, -1);
  out.rows.clear();
  out.rows.reserve(static_cast<std::size_t>(g.p[n]) + n);
  std::vector<int> super_of(n), head(ns, -1), next(ns, -1), mark(n, -1);
  for (int s = 0; s < ns; ++s)
    for (int p = start[s]; p < start[s + 1]; ++p) super_of[p] = s;
  std::vector<int>& rows = out.rows;
  for (int s = 0; s < ns; ++s) {
    const int c0 = start[s], c1 = start[s + 1];
    const std::size_t begin = rows.size();
    for (int p = c0; p < c1; ++p) rows.push_back(p), mark[p] = s;
    auto add = [&](int q) {
      if (q >= c1 && mark[q] != s) mark[q] = s, rows.push_back(q);
    };
    for (int p = c0; p < c1; ++p) {
      const int row = g.perm[p];
      for (int e = g.p[row]; e < g.p[row + 1]; ++e) add(g.pos_of[g.i[e]]);
    }
    for (int child = head[s]; child >= 0; child = next[child])
      for (int e = out.rp[child]; e < out.rp[child + 1]; ++e) add(rows[e]);
    std::sort(rows.begin() + static_cast<std::ptrdiff_t>(begin) + (c1 - c0), rows.end());
    out.rp[s + 1] = static_cast<int>(rows.size());
    if (rows.size() - begin > static_cast<std::size_t>(c1 - c0)) {
      const int p = super_of[rows[begin + (c1 - c0)]];
      out.parent[s] = p, next[s] = head[p], head[p] = s;
    }
  }
}

// The analysis' largest temporaries, kept from one analysis to the next in a thread: a first touch
// of fresh memory costs about 9 µs per 4 KiB page on the VMs this runs on, and a walking solve
// analyses its KKT pattern once per solve.
struct Scratch {
  std::vector<int> nbi, Ci, entries;
  std::vector<double> nbv;
  Supernodes fundamental, relaxed;
};

}  // namespace

std::vector<int> analyze(int n, int nz, const int* irn, const int* icn, const double* a,
                         const std::vector<char>& is_dual, Pairing pairing) {
  std::vector<int> sym;
  analyze(n, nz, irn, icn, a, is_dual, sym, pairing);
  return sym;
}

void analyze(int n, int nz, const int* irn, const int* icn, const double* a, const std::vector<char>& is_dual,
             std::vector<int>& sym, Pairing pairing) {
  thread_local Scratch w;
  if (static_cast<int>(is_dual.size()) != n) throw std::runtime_error("block LDL: is_dual has the wrong size");
  for (int k = 0; k < nz; ++k)
    if (irn[k] < 1 || irn[k] > n || icn[k] < 1 || icn[k] > n)
      throw std::runtime_error("block LDL: entry " + std::to_string(k) + " (" + std::to_string(irn[k]) + ", " +
                               std::to_string(icn[k]) + ") is outside the " + std::to_string(n) + "-row matrix");
  const auto r = [irn](int k) { return irn[k] - 1; };
  const auto c = [icn](int k) { return icn[k] - 1; };
  // The symmetric graph without the diagonal, as CSR (nbp, nbi) with |value| (nbv).
  std::vector<int> nbp(n + 1, 0);
  for (int k = 0; k < nz; ++k)
    if (r(k) != c(k)) ++nbp[r(k) + 1], ++nbp[c(k) + 1];
  for (int i = 0; i < n; ++i) nbp[i + 1] += nbp[i];
  std::vector<int> fill = nbp;
  std::vector<int>& nbi = w.nbi;
  std::vector<double>& nbv = w.nbv;
  nbi.resize(nbp[n]), nbv.resize(nbp[n]);
  for (int k = 0; k < nz; ++k)
    if (r(k) != c(k)) {
      const double v = a ? std::abs(a[k]) : 1.0;
      nbi[fill[r(k)]] = c(k), nbv[fill[r(k)]++] = v;
      nbi[fill[c(k)]] = r(k), nbv[fill[c(k)]++] = v;
    }
  // Pairing: each dual with its best unpaired primal neighbour (block_ldl.h, Pairing), fewest
  // primal neighbours first.
  std::vector<int> duals, primal_degree(n, 0), mate(n, -1);
  for (int i = 0; i < n; ++i) {
    if (!is_dual[i]) continue;
    duals.push_back(i);
    for (int q = nbp[i]; q < nbp[i + 1]; ++q) primal_degree[i] += !is_dual[nbi[q]];
  }
  std::stable_sort(duals.begin(), duals.end(), [&](int x, int y) { return primal_degree[x] < primal_degree[y]; });
  std::vector<double> row_max;  // kScaled: each row's largest |entry|, its diagonal included
  if (pairing == Pairing::kScaled) {
    row_max.assign(n, 0.0);
    std::vector<double> diagonal(n, 0.0);
    if (a)
      for (int k = 0; k < nz; ++k)
        if (r(k) == c(k)) diagonal[r(k)] += a[k];
    for (int i = 0; i < n; ++i) {
      row_max[i] = std::abs(diagonal[i]);
      for (int q = nbp[i]; q < nbp[i + 1]; ++q) row_max[i] = std::max(row_max[i], nbv[q]);
    }
  }
  for (int d : duals) {
    int best = -1;
    double best_value = 0;
    for (int q = nbp[d]; q < nbp[d + 1]; ++q) {
      const int p = nbi[q];
      if (is_dual[p] || mate[p] >= 0) continue;
      const double v = pairing == Pairing::kScaled ? nbv[q] / row_max[d] * (nbv[q] / row_max[p]) : nbv[q];
      if (v > best_value) best_value = v, best = p;
    }
    if (best >= 0) mate[best] = d, mate[d] = best;
  }
  // Nodes (a pair: primal first).
  std::vector<int> node(n, -1), first, second;
  for (int i = 0; i < n; ++i) {
    if (node[i] >= 0) continue;
    const int id = static_cast<int>(first.size());
    if (mate[i] < 0) {
      first.push_back(i), second.push_back(is_dual[i] ? kDualSingle : kPrimalSingle), node[i] = id;
    } else {
      const int p = is_dual[i] ? mate[i] : i, d = is_dual[i] ? i : mate[i];
      first.push_back(p), second.push_back(d), node[p] = node[d] = id;
    }
  }
  const int nc = static_cast<int>(first.size());
  // The nodes' graph (CSR, each neighbour once), ordered by CAMD. Unpaired duals go last (its
  // second set): eliminated before their primal neighbours, their zero diagonal would be a zero
  // pivot; last, their pivot is the Schur complement −J K⁻¹ Jᵀ.
  std::vector<int> Cp(nc + 1, 0), mark(nc, -1);
  std::vector<int>& Ci = w.Ci;
  Ci.clear();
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
  // Elimination tree and L's column counts (row subtrees), from the nodes' graph.
  std::vector<int> parent(nc, -1), count(nc, 0), flag(nc, -1);
  for (int k = 0; k < nc; ++k) {
    flag[k] = k;
    const int t = order[k];
    for (int q = Cp[t]; q < Cp[t + 1]; ++q)
      for (int i = inverse[Ci[q]]; i < k && flag[i] != k; i = parent[i]) {
        if (parent[i] == -1) parent[i] = k;
        ++count[i];
        flag[i] = k;
      }
  }
  // Positions: node j's rows, its pair's primal first.
  std::vector<int> node_start(nc + 1, 0);
  for (int j = 0; j < nc; ++j) node_start[j + 1] = node_start[j] + (second[order[j]] >= 0 ? 2 : 1);
  std::vector<int> perm(n), pivot(n), pos_of(n);
  for (int j = 0; j < nc; ++j) {
    const int t = order[j], p = node_start[j];
    perm[p] = first[t];
    if (second[t] >= 0) {
      perm[p + 1] = second[t];
      pivot[p] = layout::kPairFirst, pivot[p + 1] = layout::kPairSecond;
    } else {
      pivot[p] = second[t] == kDualSingle ? layout::kDualSingle : layout::kPrimalSingle;
    }
  }
  for (int p = 0; p < n; ++p) pos_of[perm[p]] = p;
  const Graph graph{nbp, nbi, perm, pos_of};
  // Fundamental supernodes: node j joins node j − 1's when j is its parent and only child's, and
  // L's column j − 1 is column j's pattern plus j.
  std::vector<int> children(nc, 0), start;
  for (int j = 0; j < nc; ++j)
    if (parent[j] >= 0) ++children[parent[j]];
  for (int j = 0; j < nc; ++j)
    if (j == 0 || !(parent[j - 1] == j && count[j - 1] == count[j] + 1 && children[j] == 1) ||
        node_start[j + 1] - start.back() > kMaxWidth)
      start.push_back(node_start[j]);
  start.push_back(n);
  Supernodes& fundamental = w.fundamental;
  supernode_rows(n, start, graph, fundamental);
  // Relaxed supernodes: merge a supernode into its parent when the parent follows it, if the merged
  // panel stays small or gains few explicit zeros (CHOLMOD's rule: width ≤ 4 always; ≤ 16 with
  // under 80 % zeros; ≤ 48 with under 10 %; any width with under 5 %), up to kMaxWidth columns.
  const int nf = static_cast<int>(start.size()) - 1;
  std::vector<long> width(nf), rows(nf);
  std::vector<double> zeros(nf, 0.0);
  std::vector<char> joins_previous(nf, 0);
  for (int s = 0; s < nf; ++s) {
    width[s] = start[s + 1] - start[s];
    rows[s] = fundamental.rp[s + 1] - fundamental.rp[s];
  }
  for (int s = nf - 2; s >= 0; --s) {
    if (fundamental.parent[s] != s + 1) continue;
    const long w = width[s] + width[s + 1], m = width[s] + rows[s + 1];
    const double z = zeros[s + 1] + static_cast<double>(width[s] * (m - rows[s]));
    const double total = static_cast<double>(w * m - w * (w - 1) / 2), fraction = z / total;
    const bool merge = w <= kMaxWidth && (w <= 4 || (w <= 16 && fraction < 0.8) || (w <= 48 && fraction < 0.1) ||
                                          fraction < 0.05);
    if (!merge) continue;
    width[s] = w, rows[s] = m, zeros[s] = z, joins_previous[s + 1] = 1;
  }
  std::vector<int> relaxed;
  for (int s = 0; s < nf; ++s)
    if (!joins_previous[s]) relaxed.push_back(start[s]);
  relaxed.push_back(n);
  Supernodes& sn = w.relaxed;
  supernode_rows(n, relaxed, graph, sn);
  const int ns = static_cast<int>(relaxed.size()) - 1;
  long nlx = 0, nwx = 0;
  int max_rows = 0, max_width = 0;
  for (int s = 0; s < ns; ++s) {
    const long w = relaxed[s + 1] - relaxed[s], m = sn.rp[s + 1] - sn.rp[s];
    nlx += m * w, nwx += (m - w) * w;
    max_rows = std::max(max_rows, static_cast<int>(m)), max_width = std::max(max_width, static_cast<int>(w));
  }
  if (nlx + nwx > std::numeric_limits<int>::max() / 2)
    throw std::runtime_error("block LDL: the factor of this " + std::to_string(n) + "-row matrix is too large");

  const layout::Offsets L(n, nz, ns, sn.rp[ns], static_cast<int>(nlx), static_cast<int>(nwx));
  sym.assign(L.size, 0);
  sym[layout::kMagicAt] = layout::kMagic, sym[layout::kN] = n, sym[layout::kNz] = nz, sym[layout::kSupers] = ns;
  sym[layout::kRows] = sn.rp[ns], sym[layout::kLx] = static_cast<int>(nlx), sym[layout::kWx] = static_cast<int>(nwx);
  sym[layout::kChecksum] = checksum(nz, irn, icn), sym[layout::kSize] = static_cast<int>(L.size);
  sym[layout::kMaxRows] = max_rows, sym[layout::kMaxWidth] = max_width;
  sym[layout::kPairing] = static_cast<int>(pairing);
  auto at = [&](std::size_t offset) { return sym.begin() + static_cast<std::ptrdiff_t>(offset); };
  std::copy(perm.begin(), perm.end(), at(L.perm));
  std::copy(pivot.begin(), pivot.end(), at(L.pivot));
  std::copy(relaxed.begin(), relaxed.end(), at(L.start));
  std::copy(sn.rp.begin(), sn.rp.end(), at(L.rp));
  std::copy(sn.rows.begin(), sn.rows.end(), at(L.rows));
  int* super_of = &sym[L.super_of];
  int* lx = &sym[L.lx];
  int* wx = &sym[L.wx];
  for (int s = 0; s < ns; ++s) {
    const int w = relaxed[s + 1] - relaxed[s], m = sn.rp[s + 1] - sn.rp[s];
    for (int p = relaxed[s]; p < relaxed[s + 1]; ++p) super_of[p] = s;
    lx[s + 1] = lx[s] + m * w, wx[s + 1] = wx[s] + (m - w) * w;
  }
  // Each entry's slot: entries grouped by supernode (of the lower entry's column), and each
  // supernode's rows numbered in `local`.
  std::vector<int> by_super(ns + 1, 0), local(n);
  std::vector<int>& entries = w.entries;
  entries.resize(nz);
  for (int k = 0; k < nz; ++k) ++by_super[super_of[std::min(pos_of[r(k)], pos_of[c(k)])] + 1];
  for (int s = 0; s < ns; ++s) by_super[s + 1] += by_super[s];
  {
    std::vector<int> fill(by_super.begin(), by_super.end() - 1);
    for (int k = 0; k < nz; ++k) entries[fill[super_of[std::min(pos_of[r(k)], pos_of[c(k)])]]++] = k;
  }
  for (int s = 0; s < ns; ++s) {
    const int m = sn.rp[s + 1] - sn.rp[s];
    for (int i = 0; i < m; ++i) local[sn.rows[sn.rp[s] + i]] = i;
    for (int e = by_super[s]; e < by_super[s + 1]; ++e) {
      const int k = entries[e], x = pos_of[r(k)], y = pos_of[c(k)];
      sym[L.slot + k] = lx[s] + local[std::max(x, y)] + (std::min(x, y) - relaxed[s]) * m;
      sym[L.row + k] = r(k), sym[L.col + k] = c(k);
    }
  }
}

bool matches(const int* sym, int n, int nz, const int* irn, const int* icn) {
  return sym[layout::kMagicAt] == layout::kMagic && sym[layout::kN] == n && sym[layout::kNz] == nz &&
         sym[layout::kChecksum] == checksum(nz, irn, icn);
}

Pairing pairing_of(const int* sym) { return static_cast<Pairing>(sym[layout::kPairing]); }

std::size_t analysis_size(const int* sym) { return static_cast<std::size_t>(sym[layout::kSize]); }

std::size_t factor_size(const int* sym) { return layout::Offsets(sym).f_size(); }

std::size_t solve_workspace(const int* sym) { return 4 * static_cast<std::size_t>(sym[layout::kN]); }

std::size_t estimate_factor_size(int n, int nz) {
  const layout::Offsets L(n, nz, n, 6 * n, 0, 0);
  return L.f_size() + 10 * static_cast<std::size_t>(nz);
}

std::size_t estimate_analysis_size(int n, int nz) { return layout::Offsets(n, nz, n, 6 * n, 0, 0).size; }

}  // namespace romopt::plugins::ipopt::kkt
