#include "block_ldl.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

extern "C" {
#include <suitesparse/amd.h>
}

namespace romopt::bench {

namespace {
using Block = std::array<double, 4>;
// y −= L·x for 2 × 2 blocks.
inline void subtract_product(Block& y, const Block& L, const Block& x) {
  y[0] -= L[0] * x[0] + L[1] * x[2];
  y[1] -= L[0] * x[1] + L[1] * x[3];
  y[2] -= L[2] * x[0] + L[3] * x[2];
  y[3] -= L[2] * x[1] + L[3] * x[3];
}
}  // namespace

void BlockLdl::analyze(int n, const std::vector<int>& r, const std::vector<int>& c, const std::vector<double>& a,
                       const std::vector<char>& is_dual) {
  n_ = n;
  const int nz = static_cast<int>(r.size());
  // Pair each dual row with its largest unpaired primal neighbour (rows with fewest primal
  // neighbours first).
  std::vector<std::vector<std::pair<int, double>>> nb(n);
  for (int k = 0; k < nz; ++k)
    if (r[k] != c[k]) {
      nb[r[k]].push_back({c[k], std::abs(a[k])});
      nb[c[k]].push_back({r[k], std::abs(a[k])});
    }
  std::vector<int> duals, primal_degree(n, 0), mate(n, -1);
  for (int i = 0; i < n; ++i) {
    if (!is_dual[i]) continue;
    duals.push_back(i);
    for (const auto& e : nb[i]) primal_degree[i] += !is_dual[e.first];
  }
  std::stable_sort(duals.begin(), duals.end(), [&](int x, int y) { return primal_degree[x] < primal_degree[y]; });
  unmatched_ = 0;
  for (int d : duals) {
    int best = -1;
    double best_value = 0;
    for (const auto& [p, v] : nb[d])
      if (!is_dual[p] && mate[p] < 0 && v > best_value) best_value = v, best = p;
    if (best < 0) {
      ++unmatched_;
      continue;
    }
    mate[best] = d;
    mate[d] = best;
  }
  // Nodes (a pair: primal first), AMD on their graph, renumbered in elimination order.
  std::vector<int> node(n, -1), position(n, 0), first, second;
  for (int i = 0; i < n; ++i) {
    if (node[i] >= 0) continue;
    const int id = static_cast<int>(first.size());
    if (mate[i] < 0) {
      first.push_back(i), second.push_back(-1), node[i] = id;
    } else {
      const int p = is_dual[i] ? mate[i] : i, d = is_dual[i] ? i : mate[i];
      first.push_back(p), second.push_back(d), node[p] = node[d] = id, position[d] = 1;
    }
  }
  nc_ = static_cast<int>(first.size());
  std::vector<std::vector<int>> adj(nc_);
  for (int k = 0; k < nz; ++k) {
    const int x = node[r[k]], y = node[c[k]];
    if (x != y) adj[x].push_back(y), adj[y].push_back(x);
  }
  std::vector<int> Cp(nc_ + 1, 0), Ci;
  for (int i = 0; i < nc_; ++i) {
    std::sort(adj[i].begin(), adj[i].end());
    adj[i].erase(std::unique(adj[i].begin(), adj[i].end()), adj[i].end());
    Cp[i + 1] = Cp[i] + static_cast<int>(adj[i].size());
    Ci.insert(Ci.end(), adj[i].begin(), adj[i].end());
  }
  std::vector<int> order(nc_), inverse(nc_);
  double control[AMD_CONTROL], info[AMD_INFO];
  amd_defaults(control);
  if (amd_order(nc_, Cp.data(), Ci.data(), order.data(), control, info) < 0) throw std::runtime_error("AMD failed");
  for (int t = 0; t < nc_; ++t) inverse[order[t]] = t;
  first_.resize(nc_), second_.resize(nc_), size_.resize(nc_);
  for (int t = 0; t < nc_; ++t) {
    first_[t] = first[order[t]], second_[t] = second[order[t]];
    size_[t] = second_[t] < 0 ? 1 : 2;
  }
  for (int i = 0; i < n; ++i) node[i] = inverse[node[i]];
  // Upper block pattern (diagonal blocks included) and where each triplet goes.
  std::vector<std::vector<int>> cols(nc_);
  for (int k = 0; k < nz; ++k) {
    int x = node[r[k]], y = node[c[k]];
    if (x > y) std::swap(x, y);
    cols[y].push_back(x);
  }
  Up_.assign(nc_ + 1, 0);
  for (int j = 0; j < nc_; ++j) {
    cols[j].push_back(j);
    std::sort(cols[j].begin(), cols[j].end());
    cols[j].erase(std::unique(cols[j].begin(), cols[j].end()), cols[j].end());
    Up_[j + 1] = Up_[j] + static_cast<int>(cols[j].size());
  }
  Ui_.clear();
  for (int j = 0; j < nc_; ++j) Ui_.insert(Ui_.end(), cols[j].begin(), cols[j].end());
  slot_.resize(nz), entry_.resize(nz);
  for (int k = 0; k < nz; ++k) {
    int ri = r[k], ci = c[k], x = node[ri], y = node[ci];
    if (x > y) std::swap(x, y), std::swap(ri, ci);
    slot_[k] = static_cast<int>(std::lower_bound(Ui_.begin() + Up_[y], Ui_.begin() + Up_[y + 1], x) - Ui_.begin());
    entry_[k] = position[ri] * 2 + position[ci];
  }
  Ux_.resize(Ui_.size());
  // Elimination tree and column counts of L (row subtrees).
  parent_.assign(nc_, -1), count_.assign(nc_, 0), flag_.assign(nc_, -1);
  for (int k = 0; k < nc_; ++k) {
    flag_[k] = k;
    for (int p = Up_[k]; p < Up_[k + 1]; ++p)
      for (int i = Ui_[p]; i < k && flag_[i] != k; i = parent_[i]) {
        if (parent_[i] == -1) parent_[i] = k;
        ++count_[i];
        flag_[i] = k;
      }
  }
  Lp_.assign(nc_ + 1, 0);
  for (int k = 0; k < nc_; ++k) Lp_[k + 1] = Lp_[k] + count_[k];
  Li_.resize(Lp_[nc_]), Lx_.resize(Lp_[nc_]), Dinv_.resize(nc_), Y_.assign(nc_, Block{}), pattern_.resize(nc_);
}

void BlockLdl::invert(const Block& d, int size, double pivtol, double delta, Block& inv, int& neg) {
  if (size == 1) {
    double v = d[0];
    if (std::abs(v) < pivtol) v = delta, ++nreg_;
    neg += v < 0;
    inv = {1.0 / v, 0, 0, 0};
    return;
  }
  // Symmetric 2 × 2: eigenvalues l1 ≥ l2, eigenvector (cos θ, sin θ) of l1.
  const double a = d[0], b = 0.5 * (d[1] + d[2]), c = d[3];
  const double mean = 0.5 * (a + c), half = 0.5 * (a - c), radius = std::hypot(half, b);
  double l1 = mean + radius, l2 = mean - radius;
  const double theta = radius == 0 ? 0.0 : 0.5 * std::atan2(b, half), cs = std::cos(theta), sn = std::sin(theta);
  if (std::abs(l1) < pivtol) l1 = delta, ++nreg_;
  if (std::abs(l2) < pivtol) l2 = -delta, ++nreg_;
  neg += (l1 < 0) + (l2 < 0);
  const double i1 = 1 / l1, i2 = 1 / l2, off = cs * sn * (i1 - i2);
  inv = {cs * cs * i1 + sn * sn * i2, off, off, sn * sn * i1 + cs * cs * i2};
}

int BlockLdl::factor(const std::vector<double>& a, double pivtol, double delta) {
  std::fill(Ux_.begin(), Ux_.end(), Block{});
  for (size_t k = 0; k < a.size(); ++k) Ux_[slot_[k]][entry_[k]] += a[k];
  for (int j = 0; j < nc_; ++j)  // a pair's diagonal block holds one triangle's off-diagonal entry
    if (size_[j] == 2) {
      Block& u = Ux_[Up_[j + 1] - 1];
      u[1] = u[2] = u[1] + u[2];
    }
  nreg_ = 0;
  int neg = 0;
  std::fill(flag_.begin(), flag_.end(), -1);
  for (int k = 0; k < nc_; ++k) {
    // Row k of L: the sparse triangular solve L(0:k,0:k) y = A(0:k,k), in the etree's order.
    int top = nc_;
    flag_[k] = k, count_[k] = 0, Y_[k] = Block{};
    for (int p = Up_[k]; p < Up_[k + 1]; ++p) {
      int i = Ui_[p];
      for (int e = 0; e < 4; ++e) Y_[i][e] += Ux_[p][e];
      int len = 0;
      for (; i < k && flag_[i] != k; i = parent_[i]) pattern_[len++] = i, flag_[i] = k;
      while (len > 0) pattern_[--top] = pattern_[--len];
    }
    Block d = Y_[k];
    Y_[k] = Block{};
    for (; top < nc_; ++top) {
      const int i = pattern_[top];
      const Block y = Y_[i];
      Y_[i] = Block{};
      const int end = Lp_[i] + count_[i];
      for (int p = Lp_[i]; p < end; ++p) subtract_product(Y_[Li_[p]], Lx_[p], y);
      const Block& D = Dinv_[i];  // L(k,i) = yᵀ D_i⁻¹
      const Block l = {y[0] * D[0] + y[2] * D[2], y[0] * D[1] + y[2] * D[3], y[1] * D[0] + y[3] * D[2],
                       y[1] * D[1] + y[3] * D[3]};
      subtract_product(d, l, y);
      Li_[end] = k, Lx_[end] = l, ++count_[i];
    }
    invert(d, size_[k], pivtol, delta, Dinv_[k], neg);
  }
  return neg;
}

void BlockLdl::solve(std::vector<double>& b) const {
  std::vector<std::array<double, 2>> x(nc_);
  for (int t = 0; t < nc_; ++t) x[t] = {b[first_[t]], second_[t] >= 0 ? b[second_[t]] : 0.0};
  for (int j = 0; j < nc_; ++j) {
    const auto xj = x[j];
    for (int p = Lp_[j]; p < Lp_[j + 1]; ++p) {
      const Block& L = Lx_[p];
      auto& y = x[Li_[p]];
      y[0] -= L[0] * xj[0] + L[1] * xj[1];
      y[1] -= L[2] * xj[0] + L[3] * xj[1];
    }
  }
  for (int j = 0; j < nc_; ++j) {
    const Block& D = Dinv_[j];
    const auto v = x[j];
    x[j] = {D[0] * v[0] + D[1] * v[1], D[2] * v[0] + D[3] * v[1]};
  }
  for (int j = nc_ - 1; j >= 0; --j) {
    auto s = x[j];
    for (int p = Lp_[j]; p < Lp_[j + 1]; ++p) {
      const Block& L = Lx_[p];
      const auto& y = x[Li_[p]];
      s[0] -= L[0] * y[0] + L[2] * y[1];
      s[1] -= L[1] * y[0] + L[3] * y[1];
    }
    x[j] = s;
  }
  for (int t = 0; t < nc_; ++t) {
    b[first_[t]] = x[t][0];
    if (second_[t] >= 0) b[second_[t]] = x[t][1];
  }
}

}  // namespace romopt::bench
