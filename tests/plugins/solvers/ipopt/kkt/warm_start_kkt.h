// A KKT matrix shaped like Cassie's at a warm start (docs/notes/2026-12-24-kkt.md), for the
// block LDLᵀ's tests: `stages` stages of 14 primal rows and 6 constraints. Per stage, the primal
// diagonal W + Σ is
// - 1e9 (times 0.5–2) on rows 0–5: Σ of a bound active at the start, which pins the variable;
// - 0 to 1e-11 on rows 6–9: no Hessian of their own, Σ of a bound far away;
// - 1e-9 to 1 on rows 10–11;
// - 1e-5 to 2e-5 on rows 12–13, which no constraint holds (their entries in the constraints'
//   rows are in the pattern, but zero);
// and rows 6–13 are coupled by Hessian entries of up to 0.5. Constraint c's largest entry (3 to 4)
// lies on pinned row c, an entry of 1.5 to 2 on row 6 + c (so the constraints hold rows 6–11
// well), entries of at most 0.15 on other rows 6–11 and at most 0.1 on some of the next stage's
// rows. The largest-entry pairing pairs every constraint with a pinned row and leaves the weak
// rows 1 × 1 pivots of 1e-11 or less; the scaled pairing pairs them with the constraints.
// Equilibrated, the matrix is well conditioned (about 1e5), so a solve can be checked against a
// dense one of the equilibrated matrix, and its inertia by the dense eigenvalues.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace romopt::test {

struct WarmStartKkt {
  int n = 0, primal = 0;
  std::vector<int> irn, icn;  // 1-based, lower triangle
  std::vector<double> a;
  std::vector<char> is_dual;
  Eigen::MatrixXd dense;
};

inline WarmStartKkt warm_start_kkt(int stages, unsigned seed) {
  constexpr int kPrimal = 14, kDual = 6;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  WarmStartKkt k;
  k.primal = stages * kPrimal;
  k.n = k.primal + stages * kDual;
  k.is_dual.assign(k.n, 0);
  k.dense = Eigen::MatrixXd::Zero(k.n, k.n);
  auto add = [&k](int i, int j, double v) {
    if (i < j) std::swap(i, j);
    k.irn.push_back(i + 1), k.icn.push_back(j + 1), k.a.push_back(v);
    k.dense(i, j) += v;
    if (i != j) k.dense(j, i) += v;
  };
  for (int s = 0; s < stages; ++s) {
    const int p0 = s * kPrimal;
    for (int i = 0; i < kPrimal; ++i) {
      const double d = i < 6    ? 1e9 * (0.5 + 1.5 * u(rng))
                       : i < 10 ? 1e-11 * u(rng)
                       : i < 12 ? std::pow(10.0, -9.0 + 9.0 * u(rng))
                                : 1e-5 * (1 + u(rng));
      add(p0 + i, p0 + i, d);
      for (int j = 6; j < i; ++j)
        if (u(rng) < 0.3) add(p0 + i, p0 + j, u(rng) - 0.5);
    }
    for (int c = 0; c < kDual; ++c) {
      const int row = k.primal + s * kDual + c;
      k.is_dual[row] = 1;
      add(row, row, 0.0);  // Ipopt writes the constraints' diagonal (−δc), zero here
      add(row, p0 + c, 3.0 + u(rng));
      for (int i = 6; i < 12; ++i)
        if (i == 6 + c) add(row, p0 + i, (u(rng) < 0.5 ? -1 : 1) * (1.5 + 0.5 * u(rng)));
        else if (u(rng) < 0.5) add(row, p0 + i, 0.3 * (u(rng) - 0.5));
      for (int i = 12; i < kPrimal; ++i)
        if (u(rng) < 0.5) add(row, p0 + i, 0.0 * (u(rng) - 0.5));  // in the pattern, zero at this point
      if (s + 1 < stages)
        for (int i = 0; i < kPrimal; ++i)
          if (u(rng) < 0.2) add(row, p0 + kPrimal + i, 0.2 * (u(rng) - 0.5));
    }
  }
  return k;
}

// Ruiz's equilibration of a dense symmetric matrix: d with diag(d) m diag(d) of unit row maxima.
inline Eigen::VectorXd equilibration(const Eigen::MatrixXd& m) {
  Eigen::VectorXd d = Eigen::VectorXd::Ones(m.rows());
  for (int it = 0; it < 30; ++it) {
    const Eigen::MatrixXd s = d.asDiagonal() * m * d.asDiagonal();
    const Eigen::VectorXd row_max = s.cwiseAbs().rowwise().maxCoeff();
    for (int i = 0; i < m.rows(); ++i)
      if (row_max(i) > 0) d(i) /= std::sqrt(row_max(i));
  }
  return d;
}

}  // namespace romopt::test
