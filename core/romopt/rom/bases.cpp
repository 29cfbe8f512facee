#include "romopt/rom/bases.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <deque>
#include <map>
#include <set>

#include "romopt/common/error.h"

namespace romopt::rom {

// ---------------------------------------------------------------------------------------------
// MonomialSet
namespace internal {
namespace {
void graded_rec(int var, int nvars, int remaining, std::vector<int>& cur,
                std::vector<std::vector<int>>& out, bool (*keep)(const std::vector<int>&)) {
  if (var == nvars - 1) {
    cur[var] = remaining;
    if (!keep || keep(cur)) out.push_back(cur);
    return;
  }
  for (int e = remaining; e >= 0; --e) {
    cur[var] = e;
    graded_rec(var + 1, nvars, remaining - e, cur, out, keep);
  }
}
}  // namespace

std::vector<std::vector<int>> MonomialSet::graded(int nvars, int order,
                                                  bool (*keep)(const std::vector<int>&)) {
  std::vector<std::vector<int>> out;
  if (nvars == 0) {
    out.emplace_back();
    return out;
  }
  std::vector<int> cur(nvars, 0);
  for (int d = 0; d <= order; ++d) graded_rec(0, nvars, d, cur, out, keep);
  return out;
}

MonomialSet::MonomialSet(int nvars, std::vector<std::vector<int>> exponents)
    : nvars_(nvars), exponents_(std::move(exponents)) {
  terms_.resize(exponents_.size());
  for (std::size_t k = 0; k < exponents_.size(); ++k) {
    assert(static_cast<int>(exponents_[k].size()) == nvars_);
    for (int i = 0; i < nvars_; ++i) {
      assert(exponents_[k][i] >= 0);
      if (exponents_[k][i] > 0) terms_[k].emplace_back(i, exponents_[k][i]);
      max_exp_ = std::max(max_exp_, exponents_[k][i]);
    }
    max_terms_ = std::max(max_terms_, static_cast<int>(terms_[k].size()));
  }
}

// p[i * (max_exp_ + 1) + e] = u_i^e (exact repeated products, 0^0 = 1).
void MonomialSet::powers(const Eigen::Ref<const Eigen::VectorXd>& u, std::vector<double>& p) const {
  const int w = max_exp_ + 1;
  p.resize(static_cast<std::size_t>(nvars_) * w);
  for (int i = 0; i < nvars_; ++i) {
    double v = 1.0;
    for (int e = 0; e < w; ++e) {
      p[i * w + e] = v;
      v *= u[i];
    }
  }
}

void MonomialSet::eval(const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> phi) const {
  assert(u.size() == nvars_ && phi.size() == size());
  std::vector<double> p;
  powers(u, p);
  const int w = max_exp_ + 1;
  for (int k = 0; k < size(); ++k) {
    double v = 1.0;
    for (auto [i, e] : terms_[k]) v *= p[i * w + e];
    phi[k] = v;
  }
}

void MonomialSet::gradient(const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::MatrixXd> g) const {
  assert(u.size() == nvars_ && g.rows() == size() && g.cols() == nvars_);
  std::vector<double> p;
  powers(u, p);
  const int w = max_exp_ + 1;
  g.setZero();
  for (int k = 0; k < size(); ++k) {
    const auto& t = terms_[k];
    for (std::size_t a = 0; a < t.size(); ++a) {
      double v = t[a].second * p[t[a].first * w + t[a].second - 1];
      for (std::size_t s = 0; s < t.size(); ++s)
        if (s != a) v *= p[t[s].first * w + t[s].second];
      g(k, t[a].first) = v;
    }
  }
}

void MonomialSet::second_order(const Eigen::Ref<const Eigen::VectorXd>& u,
                               const Eigen::Ref<const Eigen::VectorXd>& udot,
                               Eigen::Ref<Eigen::VectorXd> out) const {
  assert(u.size() == nvars_ && udot.size() == nvars_ && out.size() == size());
  std::vector<double> p;
  powers(u, p);
  const int w = max_exp_ + 1;
  for (int k = 0; k < size(); ++k) {
    const auto& t = terms_[k];
    double total = 0.0;
    for (std::size_t a = 0; a < t.size(); ++a) {
      const auto [ia, ea] = t[a];
      // Diagonal: e(e-1) u^(e-2) u̇².
      if (ea >= 2) {
        double v = ea * (ea - 1) * p[ia * w + ea - 2] * udot[ia] * udot[ia];
        for (std::size_t s = 0; s < t.size(); ++s)
          if (s != a) v *= p[t[s].first * w + t[s].second];
        total += v;
      }
      // Off-diagonal pairs, counted twice.
      for (std::size_t b = a + 1; b < t.size(); ++b) {
        const auto [ib, eb] = t[b];
        double v = 2.0 * ea * eb * p[ia * w + ea - 1] * p[ib * w + eb - 1] * udot[ia] * udot[ib];
        for (std::size_t s = 0; s < t.size(); ++s)
          if (s != a && s != b) v *= p[t[s].first * w + t[s].second];
        total += v;
      }
    }
    out[k] = total;
  }
}

namespace {
// A quantity along the path x(t) and its first two time derivatives.
struct Jet {
  double v0, v1, v2;
};
inline Jet mul(const Jet& a, const Jet& b) {
  return {a.v0 * b.v0, a.v1 * b.v0 + a.v0 * b.v1, a.v2 * b.v0 + 2.0 * a.v1 * b.v1 + a.v0 * b.v2};
}
// One factor h(x_c) of a monomial along the path: F = (h, ḣ, ḧ) and the partials of F with
// respect to x_c: d0 = ∂h/∂x_c (= ∂ḣ/∂ẋ_c = ∂ḧ/∂ẍ_c), d1 = ∂ḣ/∂x_c, d2 = ∂ḧ/∂x_c.
struct FactorMotion {
  Jet F;
  double d0, d1, d2;
};
}  // namespace

// φ_k = Π_a h_a is multilinear in its factors' jets: with Q_a = Π_{b≠a} (jet of h_b),
//   φ = F0 Q0,  φ̇ = F1 Q0 + F0 Q1,  φ̈ = F2 Q0 + 2 F1 Q1 + F0 Q2   (F = factor a's jet),
// so ∂/∂x_c sums, over the factors a of input c, d0 Q0 (J), d1 Q0 + d0 Q1 (∂φ̇/∂x) and
// d2 Q0 + 2 d1 Q1 + d0 Q2 (∂φ̈/∂x). Q_a comes from prefix and suffix products of the jets.
void MonomialSet::motion(std::span<const std::array<double, 4>> w, std::span<const int> col,
                         const Eigen::Ref<const Eigen::VectorXd>& xdot, const Eigen::Ref<const Eigen::VectorXd>& xddot,
                         BasisMotion& out, const std::vector<int>* features) const {
  assert(static_cast<int>(w.size()) == nvars_ && static_cast<int>(col.size()) == nvars_);
  assert(xddot.size() == xdot.size());
  const int n_in = static_cast<int>(xdot.size());
  const int rows = features ? static_cast<int>(features->size()) : size();
  out.resize(rows, n_in);
  out.J.setZero();
  out.dphidot_dx.setZero();
  out.dphiddot_dx.setZero();

  // Factor table: entry i * max_exp_ + e - 1 is h = w_i(x_c)^e, e = 1..max_exp_.
  thread_local std::vector<FactorMotion> table;
  thread_local std::vector<double> pw;
  thread_local std::vector<Jet> pre, suf;
  table.resize(static_cast<std::size_t>(nvars_) * max_exp_);
  pw.resize(max_exp_ + 1);
  pre.resize(max_terms_ + 1);
  suf.resize(max_terms_ + 1);
  for (int i = 0; i < nvars_; ++i) {
    const auto& [w0, w1, w2, w3] = w[i];
    assert(col[i] >= 0 && col[i] < n_in);
    const double vd = xdot[col[i]], vdd = xddot[col[i]];
    pw[0] = 1.0;
    for (int e = 1; e <= max_exp_; ++e) pw[e] = pw[e - 1] * w0;
    for (int e = 1; e <= max_exp_; ++e) {
      // u^e and its derivatives in u, then in x_c (Faà di Bruno through u = w(x_c)).
      const double f1 = e * pw[e - 1];
      const double f2 = e >= 2 ? e * (e - 1) * pw[e - 2] : 0.0;
      const double f3 = e >= 3 ? e * (e - 1) * (e - 2) * pw[e - 3] : 0.0;
      const double g1 = f1 * w1;
      const double g2 = f2 * w1 * w1 + f1 * w2;
      const double g3 = f3 * w1 * w1 * w1 + 3.0 * f2 * w1 * w2 + f1 * w3;
      table[i * max_exp_ + e - 1] = {{pw[e], g1 * vd, g2 * vd * vd + g1 * vdd}, g1, g2 * vd, g3 * vd * vd + g2 * vdd};
    }
  }

  for (int row = 0; row < rows; ++row) {
    const int k = features ? (*features)[row] : row;
    assert(k >= 0 && k < size());
    const auto& t = terms_[k];
    const std::size_t r = t.size();
    pre[0] = {1.0, 0.0, 0.0};
    for (std::size_t a = 0; a < r; ++a) pre[a + 1] = mul(pre[a], table[t[a].first * max_exp_ + t[a].second - 1].F);
    suf[r] = {1.0, 0.0, 0.0};
    for (std::size_t a = r; a-- > 0;) suf[a] = mul(table[t[a].first * max_exp_ + t[a].second - 1].F, suf[a + 1]);
    out.phi[row] = pre[r].v0;
    out.phidot[row] = pre[r].v1;
    out.phiddot[row] = pre[r].v2;
    for (std::size_t a = 0; a < r; ++a) {
      const FactorMotion& f = table[t[a].first * max_exp_ + t[a].second - 1];
      const Jet q = mul(pre[a], suf[a + 1]);
      const int c = col[t[a].first];
      out.J(row, c) += f.d0 * q.v0;
      out.dphidot_dx(row, c) += f.d1 * q.v0 + f.d0 * q.v1;
      out.dphiddot_dx(row, c) += f.d2 * q.v0 + 2.0 * f.d1 * q.v1 + f.d0 * q.v2;
    }
  }
  out.dphiddot_dxdot = 2.0 * out.dphidot_dx;
}

std::string MonomialSet::name(int k, const std::vector<std::string>& var_names) const {
  if (terms_[k].empty()) return "1";
  std::string s;
  for (auto [i, e] : terms_[k]) {
    if (!s.empty()) s += "*";
    s += var_names[i];
    if (e > 1) {
      s += '^';
      s += std::to_string(e);
    }
  }
  return s;
}
}  // namespace internal

// ---------------------------------------------------------------------------------------------
std::vector<int> checked_indices(int input_size, const std::vector<int>& indices, const std::string& where) {
  if (input_size < 0) throw InputError(where + "/input_size", "must be ≥ 0, got " + std::to_string(input_size));
  if (indices.empty()) {
    std::vector<int> all(input_size);
    for (int i = 0; i < input_size; ++i) all[i] = i;
    return all;
  }
  std::set<int> seen;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    if (i < 0 || i >= input_size)
      throw InputError(where + "/indices/" + std::to_string(k),
                       "index " + std::to_string(i) + " is outside the input [0, " + std::to_string(input_size) +
                           "); choose indices below input_size");
    if (!seen.insert(i).second)
      throw InputError(where + "/indices/" + std::to_string(k),
                       "index " + std::to_string(i) + " is listed twice; list each input once");
  }
  return indices;
}

namespace {
std::vector<std::string> default_names(const std::vector<int>& idx, std::vector<std::string> names,
                                       const std::string& where) {
  if (names.empty()) {
    for (int i : idx) {
      std::string n = "x";
      n += std::to_string(i);  // (not "x" + ...: gcc 12 -Wrestrict false positive)
      names.push_back(std::move(n));
    }
  } else if (names.size() != idx.size()) {
    throw InputError(where + "/names", "has " + std::to_string(names.size()) + " names for " +
                                           std::to_string(idx.size()) + " chosen inputs; give one per input");
  }
  return names;
}
void check_order(int order, const std::string& where) {
  if (order < 0 || order > 12)
    throw InputError(where + "/order", "must be in [0, 12], got " + std::to_string(order));
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// MonomialBasis
MonomialBasis::MonomialBasis(int input_size, int order, std::vector<int> indices, std::vector<std::string> names)
    : input_size_(input_size), order_(order) {
  check_order(order, "monomial");
  indices_ = checked_indices(input_size, indices, "monomial");
  names_ = default_names(indices_, std::move(names), "monomial");
  const int n = static_cast<int>(indices_.size());
  set_ = internal::MonomialSet(n, internal::MonomialSet::graded(n, order));
}

Eigen::VectorXd MonomialBasis::select(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  assert(x.size() == input_size_);
  Eigen::VectorXd v(indices_.size());
  for (std::size_t k = 0; k < indices_.size(); ++k) v[k] = x[indices_[k]];
  return v;
}

void MonomialBasis::eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const {
  set_.eval(select(x), phi);
}

void MonomialBasis::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const {
  assert(dphi.rows() == size() && dphi.cols() == input_size_);
  Eigen::MatrixXd g(size(), indices_.size());
  set_.gradient(select(x), g);
  dphi.setZero();
  for (std::size_t k = 0; k < indices_.size(); ++k) dphi.col(indices_[k]) = g.col(k);
}

void MonomialBasis::second_order(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                 Eigen::Ref<Eigen::VectorXd> out) const {
  set_.second_order(select(x), select(xdot), out);
}

void MonomialBasis::motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                           const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const {
  motion_rows(x, xdot, xddot, out, nullptr);
}

void MonomialBasis::motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                  const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                                  BasisMotion& out) const {
  motion_rows(x, xdot, xddot, out, &features);
}

void MonomialBasis::motion_rows(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out,
                                const std::vector<int>* features) const {
  assert(x.size() == input_size_ && xdot.size() == input_size_ && xddot.size() == input_size_);
  thread_local std::vector<std::array<double, 4>> w;
  w.resize(indices_.size());
  for (std::size_t k = 0; k < indices_.size(); ++k) w[k] = {x[indices_[k]], 1.0, 0.0, 0.0};
  set_.motion(w, indices_, xdot, xddot, out, features);
}

nlohmann::json MonomialBasis::description() const {
  nlohmann::json feats = nlohmann::json::array();
  for (int k = 0; k < size(); ++k) feats.push_back(set_.name(k, names_));
  return {{"type", "monomial"}, {"input_size", input_size_}, {"size", size()}, {"order", order_},
          {"indices", indices_}, {"variables", names_}, {"exponents", set_.exponents()},
          {"features", feats}};
}

// ---------------------------------------------------------------------------------------------
// TrigonometricBasis: variables u = (sin v_0, cos v_0, sin v_1, cos v_1, ...).
namespace {
bool cos_at_most_one(const std::vector<int>& e) {
  for (std::size_t i = 1; i < e.size(); i += 2)
    if (e[i] > 1) return false;
  return true;
}
}  // namespace

TrigonometricBasis::TrigonometricBasis(int input_size, int order, std::vector<int> indices, bool independent,
                                       std::vector<std::string> names)
    : input_size_(input_size), order_(order), independent_(independent) {
  check_order(order, "trigonometric");
  indices_ = checked_indices(input_size, indices, "trigonometric");
  names_ = default_names(indices_, std::move(names), "trigonometric");
  for (int i : indices_) cols_.insert(cols_.end(), {i, i});
  const int n = 2 * static_cast<int>(indices_.size());
  set_ = internal::MonomialSet(n, internal::MonomialSet::graded(n, order, independent ? &cos_at_most_one : nullptr));
}

Eigen::VectorXd TrigonometricBasis::trig(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  assert(x.size() == input_size_);
  Eigen::VectorXd u(2 * indices_.size());
  for (std::size_t k = 0; k < indices_.size(); ++k) {
    u[2 * k] = std::sin(x[indices_[k]]);
    u[2 * k + 1] = std::cos(x[indices_[k]]);
  }
  return u;
}

void TrigonometricBasis::eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const {
  set_.eval(trig(x), phi);
}

void TrigonometricBasis::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  Eigen::Ref<Eigen::MatrixXd> dphi) const {
  assert(dphi.rows() == size() && dphi.cols() == input_size_);
  const Eigen::VectorXd u = trig(x);
  Eigen::MatrixXd g(size(), u.size());
  set_.gradient(u, g);
  dphi.setZero();
  for (std::size_t k = 0; k < indices_.size(); ++k)
    dphi.col(indices_[k]) = g.col(2 * k) * u[2 * k + 1] - g.col(2 * k + 1) * u[2 * k];
}

void TrigonometricBasis::second_order(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                      Eigen::Ref<Eigen::VectorXd> out) const {
  // φ(u(x)): φ̈ = u̇ᵀ∇²φ u̇ + ∇φ·ü with u̇ = (c ẋ, −s ẋ) and, at ẍ = 0, ü = (−s ẋ², −c ẋ²).
  const Eigen::VectorXd u = trig(x);
  Eigen::VectorXd ud(u.size()), udd(u.size());
  for (std::size_t k = 0; k < indices_.size(); ++k) {
    const double xd = xdot[indices_[k]];
    ud[2 * k] = u[2 * k + 1] * xd;
    ud[2 * k + 1] = -u[2 * k] * xd;
    udd[2 * k] = -u[2 * k] * xd * xd;
    udd[2 * k + 1] = -u[2 * k + 1] * xd * xd;
  }
  set_.second_order(u, ud, out);
  Eigen::MatrixXd g(size(), u.size());
  set_.gradient(u, g);
  out += g * udd;
}

void TrigonometricBasis::motion(const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const {
  motion_rows(x, xdot, xddot, out, nullptr);
}

void TrigonometricBasis::motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x,
                                       const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                       const Eigen::Ref<const Eigen::VectorXd>& xddot,
                                       const std::vector<int>& features, BasisMotion& out) const {
  motion_rows(x, xdot, xddot, out, &features);
}

void TrigonometricBasis::motion_rows(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                     const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out,
                                     const std::vector<int>* features) const {
  assert(x.size() == input_size_ && xdot.size() == input_size_ && xddot.size() == input_size_);
  // Variables sin v and cos v with their derivatives in v up to the third.
  thread_local std::vector<std::array<double, 4>> w;
  w.resize(cols_.size());
  for (std::size_t k = 0; k < indices_.size(); ++k) {
    const double s = std::sin(x[indices_[k]]), c = std::cos(x[indices_[k]]);
    w[2 * k] = {s, c, -s, -c};
    w[2 * k + 1] = {c, -s, -c, s};
  }
  set_.motion(w, cols_, xdot, xddot, out, features);
}

nlohmann::json TrigonometricBasis::description() const {
  std::vector<std::string> vars;
  for (const auto& n : names_) {
    vars.push_back("sin(" + n + ")");
    vars.push_back("cos(" + n + ")");
  }
  nlohmann::json feats = nlohmann::json::array(), sin_e = nlohmann::json::array(), cos_e = nlohmann::json::array();
  for (int k = 0; k < size(); ++k) {
    feats.push_back(set_.name(k, vars));
    std::vector<int> a, b;
    for (std::size_t i = 0; i < indices_.size(); ++i) {
      a.push_back(set_.exponents()[k][2 * i]);
      b.push_back(set_.exponents()[k][2 * i + 1]);
    }
    sin_e.push_back(a);
    cos_e.push_back(b);
  }
  return {{"type", "trigonometric"}, {"input_size", input_size_}, {"size", size()}, {"order", order_},
          {"independent", independent_}, {"indices", indices_}, {"variables", names_},
          {"sin_exponents", sin_e}, {"cos_exponents", cos_e}, {"features", feats}};
}

// ---------------------------------------------------------------------------------------------
// LipDynamicsBasis: f = g a / h with a = y_j (j < dim-1), h = y_{dim-1}.
LipDynamicsBasis::LipDynamicsBasis(int dimension, double gravity) : dim_(dimension), g_(gravity) {
  if (dimension != 2 && dimension != 3)
    throw InputError("lip_dynamics/dimension", "must be 2 (planar: y = (x, z)) or 3 (y = (x, y, z)), got " +
                                                   std::to_string(dimension));
  if (!std::isfinite(gravity)) throw InputError("lip_dynamics/gravity", "must be finite");
}

void LipDynamicsBasis::eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const {
  assert(x.size() == 2 * dim_ && phi.size() == dim_ - 1);
  const double h = x[dim_ - 1];
  for (int j = 0; j < dim_ - 1; ++j) phi[j] = g_ * x[j] / h;
}

void LipDynamicsBasis::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const {
  assert(x.size() == 2 * dim_ && dphi.rows() == dim_ - 1 && dphi.cols() == 2 * dim_);
  const double h = x[dim_ - 1];
  dphi.setZero();
  for (int j = 0; j < dim_ - 1; ++j) {
    dphi(j, j) = g_ / h;
    dphi(j, dim_ - 1) = -g_ * x[j] / (h * h);
  }
}

void LipDynamicsBasis::second_order(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                    Eigen::Ref<Eigen::VectorXd> out) const {
  // ∂²f/∂a∂h = −g/h², ∂²f/∂h² = 2 g a/h³, ∂²f/∂a² = 0.
  const double h = x[dim_ - 1], hd = xdot[dim_ - 1];
  for (int j = 0; j < dim_ - 1; ++j)
    out[j] = -2.0 * g_ / (h * h) * xdot[j] * hd + 2.0 * g_ * x[j] / (h * h * h) * hd * hd;
}

void LipDynamicsBasis::motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                              const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const {
  assert(x.size() == 2 * dim_ && xdot.size() == 2 * dim_ && xddot.size() == 2 * dim_);
  out.resize(dim_ - 1, 2 * dim_);
  out.J.setZero();
  out.dphidot_dx.setZero();
  out.dphiddot_dx.setZero();
  const int ih = dim_ - 1;
  const double h = x[ih], hd = xdot[ih], hdd = xddot[ih];
  const double g = g_, h2 = h * h, h3 = h2 * h, h4 = h3 * h;
  for (int j = 0; j < dim_ - 1; ++j) {
    const double a = x[j], ad = xdot[j], add = xddot[j];
    // f = g a/h along the path.
    out.phi[j] = g * a / h;
    out.phidot[j] = g * (ad / h - a * hd / h2);
    out.phiddot[j] = g * (add / h - a * hdd / h2 - 2.0 * ad * hd / h2 + 2.0 * a * hd * hd / h3);
    out.J(j, j) = g / h;
    out.J(j, ih) = -g * a / h2;
    out.dphidot_dx(j, j) = -g * hd / h2;
    out.dphidot_dx(j, ih) = g * (-ad / h2 + 2.0 * a * hd / h3);
    out.dphiddot_dx(j, j) = g * (-hdd / h2 + 2.0 * hd * hd / h3);
    out.dphiddot_dx(j, ih) = g * (-add / h2 + 2.0 * a * hdd / h3 + 4.0 * ad * hd / h3 - 6.0 * a * hd * hd / h4);
  }
  out.dphiddot_dxdot = 2.0 * out.dphidot_dx;
}

nlohmann::json LipDynamicsBasis::description() const {
  const nlohmann::json feats =
      dim_ == 3 ? nlohmann::json::array({"g*y1/y3", "g*y2/y3"}) : nlohmann::json::array({"g*y1/y2"});
  const nlohmann::json inputs = dim_ == 3 ? nlohmann::json::array({"y1", "y2", "y3", "y1dot", "y2dot", "y3dot"})
                                          : nlohmann::json::array({"y1", "y2", "y1dot", "y2dot"});
  return {{"type", "lip_dynamics"}, {"input_size", input_size()}, {"size", size()}, {"dimension", dim_},
          {"gravity", g_}, {"variables", inputs}, {"features", feats}};
}

// ---------------------------------------------------------------------------------------------
// Scratch for bases that evaluate other bases' motion (composite, mirrored): per thread, one
// level per nesting depth, kept between calls so that steady-state evaluation does not allocate.
namespace {
struct MotionScratch {
  std::vector<BasisMotion> parts;
  Eigen::VectorXd x, xdot, xddot;
  std::vector<int> features;
};
class ScratchLevel {
 public:
  ScratchLevel() {
    auto& p = pool();
    if (p.size() <= depth()) p.emplace_back();  // a deque: references to other levels stay valid
    s_ = &p[depth()++];
  }
  ~ScratchLevel() { --depth(); }
  ScratchLevel(const ScratchLevel&) = delete;
  ScratchLevel& operator=(const ScratchLevel&) = delete;
  MotionScratch& get() { return *s_; }

 private:
  static std::deque<MotionScratch>& pool() {
    thread_local std::deque<MotionScratch> p;
    return p;
  }
  static std::size_t& depth() {
    thread_local std::size_t d = 0;
    return d;
  }
  MotionScratch* s_;
};
}  // namespace

// ---------------------------------------------------------------------------------------------
// CompositeBasis
CompositeBasis::CompositeBasis(std::vector<Part> parts) : parts_(std::move(parts)) {
  if (parts_.empty()) throw InputError("composite/parts", "is empty; list at least one basis");
  input_size_ = parts_[0].basis->input_size();
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    assert(parts_[i].basis);
    if (parts_[i].basis->input_size() != input_size_)
      throw InputError("composite/parts/" + std::to_string(i),
                       "has input size " + std::to_string(parts_[i].basis->input_size()) + " but part 0 has " +
                           std::to_string(input_size_) + "; all parts must take the same input");
    offsets_.push_back(size_);
    size_ += parts_[i].basis->size();
  }
}

void CompositeBasis::eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const {
  for (std::size_t i = 0; i < parts_.size(); ++i)
    parts_[i].basis->eval(x, phi.segment(offsets_[i], parts_[i].basis->size()));
}

void CompositeBasis::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const {
  for (std::size_t i = 0; i < parts_.size(); ++i)
    parts_[i].basis->jacobian(x, dphi.middleRows(offsets_[i], parts_[i].basis->size()));
}

void CompositeBasis::second_order(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                  Eigen::Ref<Eigen::VectorXd> out) const {
  for (std::size_t i = 0; i < parts_.size(); ++i)
    parts_[i].basis->second_order(x, xdot, out.segment(offsets_[i], parts_[i].basis->size()));
}

void CompositeBasis::motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                            const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const {
  ScratchLevel level;
  auto& parts = level.get().parts;
  if (parts.size() < parts_.size()) parts.resize(parts_.size());
  out.resize(size_, input_size_);
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    BasisMotion& m = parts[i];
    parts_[i].basis->motion(x, xdot, xddot, m);
    const int o = offsets_[i], n = parts_[i].basis->size();
    out.phi.segment(o, n) = m.phi;
    out.phidot.segment(o, n) = m.phidot;
    out.phiddot.segment(o, n) = m.phiddot;
    out.J.middleRows(o, n) = m.J;
    out.dphidot_dx.middleRows(o, n) = m.dphidot_dx;
    out.dphiddot_dx.middleRows(o, n) = m.dphiddot_dx;
    out.dphiddot_dxdot.middleRows(o, n) = m.dphiddot_dxdot;
  }
}

void CompositeBasis::motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                   const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                                   BasisMotion& out) const {
  ScratchLevel level;
  MotionScratch& sc = level.get();
  if (sc.parts.size() < parts_.size()) sc.parts.resize(parts_.size());
  out.resize(static_cast<int>(features.size()), input_size_);
  std::vector<int>& mine = sc.features;  // the listed features of part i, in its own numbering
  std::size_t r = 0;
  for (std::size_t i = 0; i < parts_.size() && r < features.size(); ++i) {
    const int o = offsets_[i], n = parts_[i].basis->size();
    mine.clear();
    const std::size_t r0 = r;
    while (r < features.size() && features[r] < o + n) mine.push_back(features[r++] - o);
    if (mine.empty()) continue;
    BasisMotion& m = sc.parts[i];
    parts_[i].basis->motion_subset(x, xdot, xddot, mine, m);
    const int k = static_cast<int>(mine.size()), at = static_cast<int>(r0);
    out.phi.segment(at, k) = m.phi;
    out.phidot.segment(at, k) = m.phidot;
    out.phiddot.segment(at, k) = m.phiddot;
    out.J.middleRows(at, k) = m.J;
    out.dphidot_dx.middleRows(at, k) = m.dphidot_dx;
    out.dphiddot_dx.middleRows(at, k) = m.dphiddot_dx;
    out.dphiddot_dxdot.middleRows(at, k) = m.dphiddot_dxdot;
  }
  assert(r == features.size());
}

nlohmann::json CompositeBasis::description() const {
  std::map<std::string, int> type_count;
  std::vector<nlohmann::json> descs;
  for (const auto& p : parts_) {
    descs.push_back(p.basis->description());
    ++type_count[descs.back().value("type", std::string("basis"))];
  }
  nlohmann::json parts = nlohmann::json::array(), feats = nlohmann::json::array();
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const std::string type = descs[i].value("type", std::string("basis"));
    const std::string prefix = type_count[type] > 1 ? type + "#" + std::to_string(i) + ":" : type + ":";
    if (descs[i].contains("features"))
      for (const auto& f : descs[i]["features"]) feats.push_back(prefix + f.get<std::string>());
    parts.push_back({{"plugin", parts_[i].plugin}, {"options", parts_[i].options}, {"offset", offsets_[i]},
                     {"size", parts_[i].basis->size()}, {"description", descs[i]}});
  }
  return {{"type", "composite"}, {"input_size", input_size_}, {"size", size_}, {"parts", parts},
          {"features", feats}};
}

// ---------------------------------------------------------------------------------------------
// MirroredBasis
MirroredBasis::MirroredBasis(std::shared_ptr<const Basis> basis, SignedPermutation mirror)
    : basis_(std::move(basis)), mirror_(std::move(mirror)) {
  assert(basis_);
  mirror_.check("mirror");
  if (mirror_.size() != basis_->input_size())
    throw InputError("mirror", "maps " + std::to_string(mirror_.size()) + " coordinates but the basis takes " +
                                   std::to_string(basis_->input_size()));
}

void MirroredBasis::eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const {
  basis_->eval(mirror_.apply(x), phi);
}

void MirroredBasis::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const {
  const Eigen::MatrixXd j = basis_->jacobian_matrix(mirror_.apply(x));
  // (J M)[:, index[i]] = sign[i] J[:, i].
  for (int i = 0; i < mirror_.size(); ++i) dphi.col(mirror_.index[i]) = mirror_.sign[i] * j.col(i);
}

void MirroredBasis::second_order(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                 Eigen::Ref<Eigen::VectorXd> out) const {
  basis_->second_order(mirror_.apply(x), mirror_.apply(xdot), out);
}

void MirroredBasis::motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                           const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const {
  motion_rows(x, xdot, xddot, out, nullptr);
}

void MirroredBasis::motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                  const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                                  BasisMotion& out) const {
  motion_rows(x, xdot, xddot, out, &features);
}

void MirroredBasis::motion_rows(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                                const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out,
                                const std::vector<int>* features) const {
  const int n = mirror_.size();
  assert(x.size() == n && xdot.size() == n && xddot.size() == n);
  ScratchLevel level;
  MotionScratch& s = level.get();
  if (s.parts.empty()) s.parts.resize(1);
  s.x.resize(n);
  s.xdot.resize(n);
  s.xddot.resize(n);
  for (int i = 0; i < n; ++i) {
    s.x[i] = mirror_.sign[i] * x[mirror_.index[i]];
    s.xdot[i] = mirror_.sign[i] * xdot[mirror_.index[i]];
    s.xddot[i] = mirror_.sign[i] * xddot[mirror_.index[i]];
  }
  const BasisMotion& m = s.parts[0];
  if (features) basis_->motion_subset(s.x, s.xdot, s.xddot, *features, s.parts[0]);
  else basis_->motion(s.x, s.xdot, s.xddot, s.parts[0]);
  out.resize(static_cast<int>(m.phi.size()), n);
  out.phi = m.phi;
  out.phidot = m.phidot;
  out.phiddot = m.phiddot;
  // (A M)[:, index[i]] = sign[i] A[:, i] for each derivative matrix A.
  for (int i = 0; i < n; ++i) {
    const int c = mirror_.index[i];
    const double sg = mirror_.sign[i];
    out.J.col(c) = sg * m.J.col(i);
    out.dphidot_dx.col(c) = sg * m.dphidot_dx.col(i);
    out.dphiddot_dx.col(c) = sg * m.dphiddot_dx.col(i);
    out.dphiddot_dxdot.col(c) = sg * m.dphiddot_dxdot.col(i);
  }
}

nlohmann::json MirroredBasis::description() const {
  const auto d = basis_->description();
  return {{"type", "mirrored"}, {"input_size", input_size()}, {"size", size()}, {"index", mirror_.index},
          {"sign", mirror_.sign}, {"basis", d}, {"features", d.at("features")}};
}

}  // namespace romopt::rom
