// WalkingProblem: the Hessian of the Lagrangian σ∇²f + Σ λ_i ∇²g_i (lower triangle).
//
// - The cost is quadratic: its Hessian is constant and exact.
// - Linear blocks contribute nothing; the unit-quaternion row ‖quat‖² − 1 contributes 2λ·I, exact.
// - Every other block (dynamics, kinematics, ROM, collocation, impact, landing, periodicity,
//   clearance, and any block kind added later) is handled by ONE generic code path: its
//   λ-weighted Hessian over its own local inputs, H_b = ∂(J_b(x)ᵀλ_b)/∂x_b, by forward (default)
//   or central differences of the block's exact local Jacobian (eval_block), then symmetrized. Only the
//   columns of a vertex cover of the block's second-derivative graph are perturbed (a column
//   that enters the block linearly and only multiplies covered columns, e.g. u, λ or v̇ in the
//   dynamics, needs no perturbation: its entries come from the other side by symmetry).
//   A block whose multipliers are all exactly zero contributes exactly zero and is skipped.
//
// The pattern is fixed at construction: at two random points (as for the Jacobian pattern), local
// column j is joined to column c when perturbing x_c changes any entry of the exact Jacobian's
// column j (bitwise); probed once per block signature (kind, rows, input sizes). Entries that vanish at random points with probability zero are thereby
// found; a spurious entry (round-off) only costs a stored zero.
#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <unordered_map>

#include "romopt/multibody/multibody.h"
#include "romopt/trajopt/walking_blocks.h"

namespace romopt::trajopt {

namespace mb = romopt::multibody;

namespace {

std::vector<int> global_columns(const WalkingProblem::Block& b) {
  std::vector<int> g;
  g.reserve(b.cols);
  for (const auto& r : b.inputs)
    for (int i = 0; i < r.size; ++i) g.push_back(r.offset + i);
  return g;
}

/// The difference step for a variable of magnitude |x|: ε^(1/3)·max(1, |x|) (central) or
/// ε^(1/2)·max(1, |x|) (forward), rounded so that x ± h are exact.
double fd_step(double x, bool central) {
  const double eps = std::numeric_limits<double>::epsilon();
  const double h = (central ? std::cbrt(eps) : std::sqrt(eps)) * std::max(1.0, std::abs(x));
  volatile double t = x + h;
  return t - x;
}

}  // namespace

void WalkingProblem::build_hessian_pattern() {
  const auto& model = robot_->model();
  std::vector<Eigen::VectorXd> probes;
  for (unsigned seed = 11; seed <= 12; ++seed) {
    std::mt19937 rng(seed * 7919u);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd x(layout_.n);
    for (int i = 0; i < x.size(); ++i) x(i) = u(rng);
    int k = 0;
    for (const auto& kn : layout_.knots)
      x.segment(kn.q.offset, kn.q.size) = mb::randomConfiguration(model, seed * 1000 + k++);
    probes.push_back(std::move(x));
  }

  // Global lower-triangle entries, in order of first appearance: the cost's first.
  std::unordered_map<std::int64_t, int> index;
  hess_pattern_ = optim::SparsityPattern{};
  auto entry = [&](int r, int c) {
    if (r < c) std::swap(r, c);
    const std::int64_t key = static_cast<std::int64_t>(r) * layout_.n + c;
    auto [it, inserted] = index.emplace(key, hess_pattern_.nnz());
    if (inserted) hess_pattern_.add(r, c);
    return it->second;
  };

  // Cost: f = Σ_k c_k (w_u‖u_k‖² + w_v‖v_k‖² + w_v̇‖v̇_k‖² + w_λ‖λ_k‖² + w_hip Σ q_hip²) + w_du Σ‖u_{k+1} − u_k‖².
  cost_hess_.clear();
  const auto& w = options_.weights;
  auto diag = [&](const Range& r, double value) {
    if (value == 0.0) return;
    for (int i = 0; i < r.size; ++i) cost_hess_.push_back({entry(r.offset + i, r.offset + i), value});
  };
  for (int k = 0; k < N_; ++k) {
    const auto& kn = layout_.knots[k];
    const double c = (k == 0 || k == N_ - 1) ? 0.5 * h_ : h_;
    diag(kn.u, 2 * c * w.u);
    diag(kn.v, 2 * c * w.v);
    diag(kn.vd, 2 * c * w.vdot);
    diag(kn.lambda, 2 * c * w.lambda);
    if (w.hip_roll_yaw != 0.0)
      for (int i : hip_q_) cost_hess_.push_back({entry(kn.q.offset + i, kn.q.offset + i), 2 * c * w.hip_roll_yaw});
    if (k + 1 < N_ && w.input_rate != 0.0) {
      const auto& nx = layout_.knots[k + 1];
      diag(kn.u, 2 * w.input_rate);
      diag(nx.u, 2 * w.input_rate);
      for (int i = 0; i < kn.u.size; ++i) cost_hess_.push_back({entry(nx.u.offset + i, kn.u.offset + i), -2 * w.input_rate});
    }
  }

  Workspace& ws = *ws_;
  Eigen::VectorXd vals;
  Eigen::MatrixXd J0, J1;
  std::map<std::vector<int>, std::vector<std::vector<char>>> adjacency;
  for (auto& b : blocks_) {
    b.hess.clear();
    b.hess_cover.clear();
    b.in_cover.assign(b.cols, 0);
    if (b.kind == BlockKind::kLinear) continue;
    const std::vector<int> gcol = global_columns(b);
    if (b.kind == BlockKind::kQuatNorm) {  // analytic: 2λ on the quaternion's diagonal
      for (int i = 3; i < 7; ++i) b.hess.push_back({i, i, entry(gcol[i], gcol[i])});
      continue;
    }
    // Adjacency of the second-derivative graph (symmetric, with self-loops), probed once per
    // block signature: eval_block is a function of the block's kind and input values only (not
    // of its knot index), so blocks of one kind with the same input sizes share it.
    std::vector<int> sig = {static_cast<int>(b.kind), b.rows};
    for (const auto& r : b.inputs) sig.push_back(r.size);
    auto found = adjacency.find(sig);
    if (found == adjacency.end()) {
      std::vector<std::vector<char>> a(b.cols, std::vector<char>(b.cols, 0));
      for (const auto& x0 : probes) {
        eval_block(ws, b, x0, vals, &J0);
        ws.xh = x0;
        for (int c = 0; c < b.cols; ++c) {
          const double keep = ws.xh(gcol[c]);
          ws.xh(gcol[c]) = keep + 0.3;
          eval_block(ws, b, ws.xh, vals, &J1);
          ws.xh(gcol[c]) = keep;
          for (int j = 0; j < b.cols; ++j)
            for (int r = 0; r < b.rows; ++r)
              if (!(J1(r, j) == J0(r, j))) {  // NaN-safe: a NaN also marks the entry
                a[j][c] = a[c][j] = 1;
                break;
              }
        }
      }
      found = adjacency.emplace(sig, std::move(a)).first;
    }
    const std::vector<std::vector<char>>& adj = found->second;
    // Greedy vertex cover: self-loops first, then the column covering most open edges.
    std::vector<std::vector<char>> open = adj;
    auto take = [&](int c) {
      b.in_cover[c] = 1;
      for (int j = 0; j < b.cols; ++j) open[c][j] = open[j][c] = 0;
    };
    for (int c = 0; c < b.cols; ++c)
      if (adj[c][c]) take(c);
    for (;;) {
      int best = -1, best_deg = 0;
      for (int c = 0; c < b.cols; ++c) {
        int deg = 0;
        for (int j = 0; j < b.cols; ++j) deg += open[c][j];
        if (deg > best_deg) best = c, best_deg = deg;
      }
      if (best < 0) break;
      take(best);
    }
    for (int c = 0; c < b.cols; ++c)
      if (b.in_cover[c]) b.hess_cover.push_back(c);
    for (int i = 0; i < b.cols; ++i)
      for (int j = 0; j <= i; ++j)
        if (adj[i][j]) {
          const int gi = gcol[i], gj = gcol[j];
          assert(gi != gj || i == j);  // no block lists a variable twice
          if (gi >= gj) b.hess.push_back({i, j, entry(gi, gj)});
          else b.hess.push_back({j, i, entry(gj, gi)});
        }
  }
}

// Block b's λ-weighted Hessian at w.xh (restored on return) into out (b.hess order). Returns 0
// for a block that contributes nothing (out untouched), 1 when out is filled, −1 on failure.
int WalkingProblem::block_hessian(Workspace& w, const Block& b, const Eigen::VectorXd& lambda,
                                  Eigen::VectorXd& out) const {
  if (b.hess.empty()) return 0;
  const Eigen::VectorXd lam = lambda.segment(b.row, b.rows);
  if ((lam.array() == 0.0).all()) return 0;  // the contribution is linear in λ_b: exactly zero
  out.resize(static_cast<Eigen::Index>(b.hess.size()));
  if (b.kind == BlockKind::kQuatNorm) {
    out.setConstant(2.0 * lam(0));
    return 1;
  }
  const std::vector<int> gcol = global_columns(b);
  const int nc = static_cast<int>(b.hess_cover.size());
  w.Hcols.resize(b.cols, nc);
  std::vector<int> pos(b.cols, -1);
  const bool central = hess_differences_ == HessianDifferences::kCentral;
  if (!central) {
    eval_block(w, b, w.xh, w.vh, &w.Jm);
    w.hcol.noalias() = w.Jm.transpose() * lam;
  }
  for (int k = 0; k < nc; ++k) {
    const int c = b.hess_cover[k];
    pos[c] = k;
    const int g = gcol[c];
    const double keep = w.xh(g);
    if (central) {
      const double h = fd_step(keep, true);
      w.xh(g) = keep + h;
      eval_block(w, b, w.xh, w.vh, &w.Jp);
      w.xh(g) = keep - h;
      eval_block(w, b, w.xh, w.vh, &w.Jm);
      w.xh(g) = keep;
      w.Hcols.col(k).noalias() = (w.Jp - w.Jm).transpose() * lam;
      w.Hcols.col(k) /= 2 * h;
    } else {
      const double h = fd_step(keep, false);
      w.xh(g) = keep + h;
      eval_block(w, b, w.xh, w.vh, &w.Jp);
      w.xh(g) = keep;
      w.Hcols.col(k).noalias() = w.Jp.transpose() * lam;
      w.Hcols.col(k) -= w.hcol;
      w.Hcols.col(k) /= h;
    }
  }
  if (!w.Hcols.allFinite()) return -1;
  for (size_t n = 0; n < b.hess.size(); ++n) {
    const auto& e = b.hess[n];
    // H(i, j) = ∂(Jᵀλ)_i/∂x_j (column j perturbed) = ∂(Jᵀλ)_j/∂x_i
    double v;
    if (pos[e.j] >= 0 && pos[e.i] >= 0) v = 0.5 * (w.Hcols(e.i, pos[e.j]) + w.Hcols(e.j, pos[e.i]));
    else if (pos[e.j] >= 0) v = w.Hcols(e.i, pos[e.j]);
    else v = w.Hcols(e.j, pos[e.i]);
    out(static_cast<Eigen::Index>(n)) = v;
  }
  return 1;
}

bool WalkingProblem::hessian(const optim::ConstVectorRef& x, double sigma, const optim::ConstVectorRef& lambda,
                             optim::VectorRef values) const {
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(hess_pattern_.nnz());
  for (const auto& e : cost_hess_) acc(e.nnz) += sigma * e.value;
  Workspace& w = *ws_;
  const Eigen::VectorXd lam = lambda;
  const Eigen::VectorXd xv = x;
  w.xh = xv;
  for (auto& tw : thread_ws_) tw->xh = xv;
  const int nb = static_cast<int>(blocks_.size());
  w.hblock.resize(nb);
  w.hstate.assign(nb, 0);
  std::atomic<bool> failed{false};
  // Blocks in parallel, each into its own buffer; then summed in block order (the same
  // additions in the same order for every thread count).
  for_each_block([&](Workspace& tw, int i) {
    if (failed.load(std::memory_order_relaxed)) return;
    int st = -1;
    try {
      st = block_hessian(tw, blocks_[i], lam, w.hblock[i]);
    } catch (const std::exception&) {
      st = -1;
    }
    w.hstate[i] = static_cast<signed char>(st);
    if (st < 0) failed = true;
  });
  bool ok = !failed;
  for (int i = 0; ok && i < nb; ++i) {
    if (w.hstate[i] <= 0) continue;
    const auto& hess = blocks_[i].hess;
    const Eigen::VectorXd& hb = w.hblock[i];
    for (size_t n = 0; n < hess.size(); ++n) acc(hess[n].nnz) += hb(static_cast<Eigen::Index>(n));
  }
  values = acc;
  hess_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++hess_calls_;
  return ok && values.allFinite();
}

}  // namespace romopt::trajopt
