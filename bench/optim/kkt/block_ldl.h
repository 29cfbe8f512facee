// A sparse LDLᵀ of a symmetric saddle-point (KKT) matrix with FIXED pivots: every dual row is
// paired with one primal neighbour (the largest |entry| of the first matrix, greedily), each pair
// is one 2 × 2 pivot, the rest are 1 × 1, and AMD orders the compressed graph. Up-looking
// (the LDL algorithm of Davis, over 2 × 2 blocks). A pivot whose eigenvalue is below `pivtol` in
// magnitude is replaced by ±delta (+ for a single, one + and one − for a pair) and counted.
//
// An experiment, not a solver of the toolkit: it measures whether such a factorization keeps
// MUMPS's inertia and accuracy on the KKT systems Ipopt factors, and what it costs
// (docs/results.md, "The five-link's cold solve: a KKT solver of its own").
#pragma once

#include <array>
#include <vector>

namespace romopt::bench {

class BlockLdl {
 public:
  /// Triplets (0-based, either triangle, duplicates summed) of an n × n matrix with values a;
  /// is_dual[i] marks the constraint rows. The pairing and the ordering use these values.
  void analyze(int n, const std::vector<int>& r, const std::vector<int>& c, const std::vector<double>& a,
               const std::vector<char>& is_dual);
  /// Factors new values on the analyzed pattern; returns the number of negative eigenvalues.
  int factor(const std::vector<double>& a, double pivtol, double delta);
  /// b ← K⁻¹ b (with the factor's regularized pivots).
  void solve(std::vector<double>& b) const;

  int nodes() const { return nc_; }
  int unmatched_duals() const { return unmatched_; }
  int regularized() const { return nreg_; }
  long block_entries() const { return static_cast<long>(Li_.size()); }

 private:
  using Block = std::array<double, 4>;  // row-major 2 × 2
  void invert(const Block& d, int size, double pivtol, double delta, Block& inv, int& neg);

  int n_ = 0, nc_ = 0, unmatched_ = 0, nreg_ = 0;
  std::vector<int> first_, second_, size_;  // node members (second −1 for a single)
  std::vector<int> Up_, Ui_, slot_, entry_;  // block upper pattern; triplet → block, entry
  std::vector<Block> Ux_;
  std::vector<int> parent_, count_, Lp_, Li_, flag_, pattern_;
  std::vector<Block> Lx_, Dinv_, Y_;
};

}  // namespace romopt::bench
