#include "romopt/optim/lagrangian_hessian_fd.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "romopt/optim/nlp_evaluator.h"

namespace romopt::optim {

namespace {

/// Sorted, unique lower-triangle entries per column: rows_of[c] = rows r ≥ c.
std::vector<std::vector<int>> lower_columns(const SparsityPattern& p, int n) {
  std::vector<std::vector<int>> cols(n);
  for (int k = 0; k < p.nnz(); ++k) {
    const int r = std::max(p.rows[k], p.cols[k]), c = std::min(p.rows[k], p.cols[k]);
    cols[c].push_back(r);
  }
  for (auto& c : cols) {
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
  }
  return cols;
}

SparsityPattern from_columns(const std::vector<std::vector<int>>& cols) {
  SparsityPattern out;
  for (int c = 0; c < static_cast<int>(cols.size()); ++c)
    for (int r : cols[c]) out.add(r, c);
  return out;
}

}  // namespace

SparsityPattern lagrangian_hessian_pattern(const SparsityPattern& jacobian, int n, const SparsityPattern& extra) {
  int m = 0;
  for (int r : jacobian.rows) m = std::max(m, r + 1);
  std::vector<std::vector<int>> row_vars(m);
  for (int k = 0; k < jacobian.nnz(); ++k) row_vars[jacobian.rows[k]].push_back(jacobian.cols[k]);
  SparsityPattern all = extra;
  for (int j = 0; j < n; ++j) all.add(j, j);
  for (const auto& vars : row_vars)
    for (int a : vars)
      for (int b : vars)
        if (a >= b) all.add(a, b);
  return from_columns(lower_columns(all, n));
}

std::vector<int> color_symmetric_columns(const SparsityPattern& lower, int n, int& colors) {
  // adj[j]: rows i with H_ij ≠ 0 (both triangles, diagonal included)
  std::vector<std::vector<int>> adj(n);
  for (int k = 0; k < lower.nnz(); ++k) {
    const int r = lower.rows[k], c = lower.cols[k];
    adj[c].push_back(r);
    if (r != c) adj[r].push_back(c);
  }
  for (int j = 0; j < n; ++j) adj[j].push_back(j);
  std::vector<int> color(n, -1), forbidden;  // forbidden[c] == j: colour c is taken near j
  colors = 0;
  for (int j = 0; j < n; ++j) {
    for (int i : adj[j])
      for (int k : adj[i])
        if (color[k] >= 0) forbidden[color[k]] = j;
    int c = 0;
    while (c < colors && forbidden[c] == j) ++c;
    if (c == colors) {
      ++colors;
      forbidden.push_back(-1);
    }
    color[j] = c;
  }
  return color;
}

SparsityPattern objective_hessian_pattern(const NlpProblem& p, const Eigen::VectorXd& x, double step, bool& ok,
                                          std::string& message) {
  NlpEvaluator ev(p);
  const int n = ev.n();
  Eigen::VectorXd g0(n), g1(n), xp = x;
  SparsityPattern out;
  ok = ev.gradient(x.data(), g0.data());
  for (int j = 0; ok && j < n; ++j) {
    xp[j] = x[j] + step * std::max(1.0, std::abs(x[j]));
    ok = ev.gradient(xp.data(), g1.data());
    xp[j] = x[j];
    for (int i = j; ok && i < n; ++i)
      if (g1[i] != g0[i]) out.add(i, j);
  }
  if (!ok) message = "objective Hessian pattern: " + ev.first_failure_message();
  return out;
}

FdHessian lagrangian_hessian_fd(const NlpProblem& p, const Eigen::VectorXd& x, double sigma,
                                const Eigen::VectorXd& lambda_g, const FdHessianOptions& opt) {
  NlpEvaluator ev(p);
  const int n = ev.n(), m = ev.m();
  assert(x.size() == n && lambda_g.size() == m);
  (void)m;
  FdHessian out;
  SparsityPattern objective;
  if (opt.probe_objective) {
    objective = objective_hessian_pattern(p, x, opt.step, out.ok, out.message);
    out.gradient_probes = n;
    if (!out.ok) return out;
  }
  const SparsityPattern jac = p.jacobian_structure();
  out.pattern = lagrangian_hessian_pattern(jac, n, objective);
  const std::vector<int> color = color_symmetric_columns(out.pattern, n, out.colors);

  // Each lower entry k = (r, c) is read twice: row r of column c, and row c of column r.
  std::vector<std::vector<std::pair<int, int>>> reads(n);  // per column: (entry, row)
  for (int k = 0; k < out.pattern.nnz(); ++k) {
    const int r = out.pattern.rows[k], c = out.pattern.cols[k];
    reads[c].emplace_back(k, r);
    if (r != c) reads[r].emplace_back(k, c);
  }
  std::vector<std::vector<int>> members(out.colors);
  for (int j = 0; j < n; ++j) members[color[j]].push_back(j);
  Eigen::VectorXd h(n);
  for (int j = 0; j < n; ++j) h[j] = opt.step * std::max(1.0, std::abs(x[j]));

  Eigen::VectorXd sum = Eigen::VectorXd::Zero(out.pattern.nnz());
  std::vector<int> count(out.pattern.nnz(), 0);
  Eigen::VectorXd xs = x, grad(n), jv(ev.jac_nnz()), gl[2] = {Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int c = 0; c < out.colors; ++c) {
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? 1.0 : -1.0;
      xs = x;
      for (int j : members[c]) xs[j] += s * h[j];
      if (!ev.gradient(xs.data(), grad.data()) || !ev.jacobian(xs.data(), jv.data())) {
        out.ok = false;
        out.message = "finite-difference Hessian: " + ev.first_failure_message();
        return out;
      }
      gl[side] = sigma * grad;
      for (int k = 0; k < jac.nnz(); ++k) gl[side][jac.cols[k]] += jv[k] * lambda_g[jac.rows[k]];
    }
    const Eigen::VectorXd diff = 0.5 * (gl[0] - gl[1]);
    for (int j : members[c])
      for (const auto& [k, row] : reads[j]) {
        sum[k] += diff[row] / h[j];
        ++count[k];
      }
  }
  out.values.resize(out.pattern.nnz());
  for (int k = 0; k < out.pattern.nnz(); ++k) out.values[k] = sum[k] / count[k];
  return out;
}

}  // namespace romopt::optim
