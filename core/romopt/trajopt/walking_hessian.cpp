// WalkingProblem: the Hessian of the Lagrangian σ∇²f + Σ λ_i ∇²g_i (lower triangle).
//
// - The cost is quadratic: its Hessian is constant and exact.
// - Linear blocks contribute nothing; the unit-quaternion row ‖quat‖² − 1 contributes 2λ·I, exact.
// - Every other block (dynamics, kinematics, ROM, impact, landing, periodicity, clearance, and any
//   block kind added later) is handled by ONE generic code path: its λ-weighted Hessian over its
//   own local inputs, H_b = ∂(J_b(x)ᵀλ_b)/∂x_b, by forward (default) or central differences of
//   the block's exact local Jacobian (eval_block), then symmetrized. Only the columns of a vertex
//   cover of the block's second-derivative graph are perturbed (a column that enters the block
//   linearly and only multiplies covered columns, e.g. u, λ or v̇ in the dynamics, needs no
//   perturbation: its entries come from the other side by symmetry).
// - The collocation blocks are compositions F(z(x)) of the collocation point z (Hermite–Simpson
//   interpolation of the two knots) and a function F of it; their Hessian is the chain rule's
//   Aᵀ ∇²_z(λᵀF) A + Σ μ_k ∇²z_k, the same differences applied to F over z and to z(x)
//   (composite_hessian): about a third of the Jacobian evaluations of differencing over x.
// - A block whose multipliers are all exactly zero contributes exactly zero and is skipped.
//
// The pattern is fixed at construction: at two random points (as for the Jacobian pattern), local
// column j is joined to column c when perturbing x_c changes any entry of the exact Jacobian's
// column j (bitwise); probed once per block signature (kind, rows, input sizes), and so are the
// covers of the inner functions F and of the maps z(x). Entries that vanish at random points with
// probability zero are thereby found; a spurious entry (round-off) only costs a stored zero.
#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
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

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using Adjacency = std::vector<std::vector<char>>;
/// jac(x, J): a function's exact Jacobian at the local point x.
using JacobianFn = std::function<void(const Vec&, Mat&)>;
/// grad(x, g): g = J(x)ᵀλ, the gradient of a λ-weighted function at the local point x.
using GradientFn = std::function<void(const Vec&, Vec&)>;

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

/// Adds to `a` (n × n, symmetric, with self-loops) the second-derivative graph of a function at
/// x0: column j is joined to c when moving x_c by 0.3 changes any entry of the exact Jacobian's
/// column j (bitwise; a NaN also marks the entry).
void add_curvature_graph(const JacobianFn& jac, const Vec& x0, Adjacency& a) {
  Mat J0, J1;
  Vec x = x0;
  jac(x, J0);
  for (int c = 0; c < x.size(); ++c) {
    x(c) = x0(c) + 0.3;
    jac(x, J1);
    x(c) = x0(c);
    for (int j = 0; j < J0.cols(); ++j)
      for (int r = 0; r < J0.rows(); ++r)
        if (!(J1(r, j) == J0(r, j))) {
          a[j][c] = a[c][j] = 1;
          break;
        }
  }
}

/// A greedy vertex cover of a graph: self-loops first, then the column covering most open edges.
std::vector<int> vertex_cover(const Adjacency& adj) {
  const int n = static_cast<int>(adj.size());
  Adjacency open = adj;
  std::vector<char> in(n, 0);
  auto take = [&](int c) {
    in[c] = 1;
    for (int j = 0; j < n; ++j) open[c][j] = open[j][c] = 0;
  };
  for (int c = 0; c < n; ++c)
    if (adj[c][c]) take(c);
  for (;;) {
    int best = -1, best_deg = 0;
    for (int c = 0; c < n; ++c) {
      int deg = 0;
      for (int j = 0; j < n; ++j) deg += open[c][j];
      if (deg > best_deg) best = c, best_deg = deg;
    }
    if (best < 0) break;
    take(best);
  }
  std::vector<int> cover;
  for (int c = 0; c < n; ++c)
    if (in[c]) cover.push_back(c);
  return cover;
}

/// Columns k of a λ-weighted Hessian ∇²(λᵀf) at x, for c = cover[k], by differences of its exact
/// gradient (x is restored): forward (∇(x + h e_c) − ∇(x)) / h, central (∇(x + h e_c) − ∇(x − h e_c)) / 2h.
/// g0 = ∇(x) (always computed for forward differences, for central ones when want_g0).
void hessian_columns(const GradientFn& grad, Vec& x, const std::vector<int>& cover, bool central, bool want_g0,
                     Mat& Hcols, Vec& g0) {
  if (!central || want_g0) grad(x, g0);
  Vec gp, gm;
  Hcols.resize(x.size(), static_cast<Eigen::Index>(cover.size()));
  for (size_t k = 0; k < cover.size(); ++k) {
    const int c = cover[k];
    const double keep = x(c);
    const double h = fd_step(keep, central);
    x(c) = keep + h;
    grad(x, gp);
    if (central) {
      x(c) = keep - h;
      grad(x, gm);
      Hcols.col(static_cast<Eigen::Index>(k)) = (gp - gm) / (2 * h);
    } else {
      Hcols.col(static_cast<Eigen::Index>(k)) = (gp - g0) / h;
    }
    x(c) = keep;
  }
}

/// hessian_columns over a block's own inputs (global columns gcol of xh), perturbing xh in place
/// and restoring it: grad_at_xh(g) evaluates the λ-weighted gradient at the current xh.
void block_hessian_columns(Vec& xh, const std::vector<int>& gcol, const std::function<void(Vec&)>& grad_at_xh,
                           const std::vector<int>& cover, bool central, Vec& xloc, Mat& Hcols, Vec& g0) {
  const int n = static_cast<int>(gcol.size());
  xloc.resize(n);
  for (int i = 0; i < n; ++i) xloc(i) = xh(gcol[i]);
  const GradientFn grad = [&](const Vec& xl, Vec& g) {
    for (int i = 0; i < n; ++i) xh(gcol[i]) = xl(i);
    grad_at_xh(g);
  };
  hessian_columns(grad, xloc, cover, central, false, Hcols, g0);
  for (int i = 0; i < n; ++i) xh(gcol[i]) = xloc(i);
}

/// H(i, j) from the cover's columns (pos[c] = k for c = cover[k], −1 outside the cover): the mean
/// of both estimates where both columns were perturbed, the one estimate otherwise, 0 where
/// neither was (no edge joins two columns outside a vertex cover).
double symmetric_entry(const Mat& Hcols, const std::vector<int>& pos, int i, int j) {
  if (pos[i] >= 0 && pos[j] >= 0) return 0.5 * (Hcols(i, pos[j]) + Hcols(j, pos[i]));
  if (pos[j] >= 0) return Hcols(i, pos[j]);
  if (pos[i] >= 0) return Hcols(j, pos[i]);
  return 0.0;
}

std::vector<int> positions(const std::vector<int>& cover, int n) {
  std::vector<int> pos(n, -1);
  for (size_t k = 0; k < cover.size(); ++k) pos[cover[k]] = static_cast<int>(k);
  return pos;
}

/// H += the dense symmetric matrix (n × n) of the cover's columns.
void add_dense(const Mat& Hcols, const std::vector<int>& cover, Mat& H) {
  const int n = static_cast<int>(H.rows());
  const std::vector<int> pos = positions(cover, n);
  for (size_t k = 0; k < cover.size(); ++k) {
    const int c = cover[k];
    for (int i = 0; i < n; ++i) {
      if (pos[i] >= 0 && pos[i] < static_cast<int>(k)) continue;  // that pair was set from column i
      const double v = symmetric_entry(Hcols, pos, i, c);
      H(i, c) += v;
      if (i != c) H(c, i) += v;
    }
  }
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
  // A block's function of its local inputs (the rest of ws.xh stays at the probe).
  auto local = [&](const Block& b, const std::vector<int>& gcol, bool map) -> JacobianFn {
    return [&, gcol, map](const Vec& xl, Mat& J) {
      for (size_t i = 0; i < gcol.size(); ++i) ws.xh(gcol[i]) = xl(static_cast<Eigen::Index>(i));
      if (!map) return eval_block(ws, b, ws.xh, vals, &J);
      collocation_point(ws, b, ws.xh, ws.z, &ws.A);
      J = Mat(ws.A);
    };
  };
  auto gather = [](const Vec& x, const std::vector<int>& gcol) {
    Vec xl(static_cast<Eigen::Index>(gcol.size()));
    for (size_t i = 0; i < gcol.size(); ++i) xl(static_cast<Eigen::Index>(i)) = x(gcol[i]);
    return xl;
  };
  // Graphs and covers are probed once per block signature: eval_block is a function of the
  // block's kind and input values only (not of its knot index), so blocks of one kind with the
  // same input sizes share them.
  std::map<std::vector<int>, Adjacency> graphs;
  auto graph_of = [&](const Block& b, bool map) -> const Adjacency& {
    std::vector<int> sig = {static_cast<int>(b.kind), b.rows, map ? 1 : 0};
    for (const auto& r : b.inputs) sig.push_back(r.size);
    auto found = graphs.find(sig);
    if (found != graphs.end()) return found->second;
    Adjacency a(b.cols, std::vector<char>(b.cols, 0));
    const std::vector<int> gcol = global_columns(b);
    for (const auto& x0 : probes) {
      ws.xh = x0;
      add_curvature_graph(local(b, gcol, map), gather(x0, gcol), a);
    }
    return graphs.emplace(sig, std::move(a)).first->second;
  };
  // The collocation blocks' inner functions over z: probed at random collocation points.
  for (auto& f : inner_blocks_) {
    Adjacency a(f.cols, std::vector<char>(f.cols, 0));
    for (unsigned seed = 11; seed <= 12; ++seed) {
      std::mt19937 rng(seed * 6007u);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      Vec z(f.cols);
      for (int i = 0; i < z.size(); ++i) z(i) = u(rng);
      z.segment(f.inputs[0].offset, f.inputs[0].size) = mb::randomConfiguration(model, seed);
      add_curvature_graph([&](const Vec& zz, Mat& J) { eval_block(ws, f, zz, vals, &J); }, z, a);
    }
    f.hess_cover = vertex_cover(a);
  }

  for (auto& b : blocks_) {
    b.hess.clear();
    b.hess_cover.clear();
    b.map_cover.clear();
    if (b.kind == BlockKind::kLinear) continue;
    const std::vector<int> gcol = global_columns(b);
    if (b.kind == BlockKind::kQuatNorm) {  // analytic: 2λ on the quaternion's diagonal
      for (int i = 3; i < 7; ++i) b.hess.push_back({i, i, entry(gcol[i], gcol[i])});
      continue;
    }
    const Adjacency& adj = graph_of(b, false);
    if (b.inner >= 0) b.map_cover = vertex_cover(graph_of(b, true));
    else b.hess_cover = vertex_cover(adj);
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
  if (b.inner >= 0) return composite_hessian(w, b, lam, out);
  block_hessian_columns(
      w.xh, global_columns(b),
      [&](Vec& g) {
        eval_block(w, b, w.xh, w.vh, &w.Jp);
        g.noalias() = w.Jp.transpose() * lam;
      },
      b.hess_cover, hess_differences_ == HessianDifferences::kCentral, w.xloc, w.Hcols, w.hcol);
  if (!w.Hcols.allFinite()) return -1;
  const std::vector<int> pos = positions(b.hess_cover, b.cols);
  for (size_t n = 0; n < b.hess.size(); ++n)
    out(static_cast<Eigen::Index>(n)) = symmetric_entry(w.Hcols, pos, b.hess[n].i, b.hess[n].j);
  return 1;
}

// A collocation block g(x) = F(z(x)) (Block::inner) by the chain rule:
//   ∇²(λᵀg) = Aᵀ ∇²_z(λᵀF) A + Σ_k μ_k ∇²z_k(x),   A = ∂z/∂x,  μ = (∂F/∂z)ᵀλ,
// the first from differences of F's exact Jacobian over F's own cover (a collocation point's
// configuration and velocity: 37 columns on Cassie instead of the block's 110), the second from
// differences of Aᵀμ over the columns where z(x) is curved (the base quaternions).
int WalkingProblem::composite_hessian(Workspace& w, const Block& b, const Eigen::VectorXd& lam,
                                      Eigen::VectorXd& out) const {
  const Block& f = inner_blocks_[b.inner];
  const bool central = hess_differences_ == HessianDifferences::kCentral;
  collocation_point(w, b, w.xh, w.z, &w.A);
  const GradientFn fgrad = [&](const Vec& z, Vec& g) {
    eval_block(w, f, z, w.vh, &w.Jp);
    g.noalias() = w.Jp.transpose() * lam;
  };
  hessian_columns(fgrad, w.z, f.hess_cover, central, true, w.Hcols, w.zgrad);
  if (!w.Hcols.allFinite()) return -1;
  w.Hz.setZero(f.cols, f.cols);
  add_dense(w.Hcols, f.hess_cover, w.Hz);
  w.HzA.noalias() = w.Hz * w.A;
  w.Hx.noalias() = w.A.transpose() * w.HzA;
  if (!b.map_cover.empty()) {
    block_hessian_columns(
        w.xh, global_columns(b),
        [&](Vec& g) {
          collocation_point(w, b, w.xh, w.z2, &w.A2);
          g.noalias() = w.A2.transpose() * w.zgrad;
        },
        b.map_cover, central, w.xloc, w.Hcols, w.hcol);
    if (!w.Hcols.allFinite()) return -1;
    add_dense(w.Hcols, b.map_cover, w.Hx);
  }
  for (size_t n = 0; n < b.hess.size(); ++n) out(static_cast<Eigen::Index>(n)) = w.Hx(b.hess[n].i, b.hess[n].j);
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
