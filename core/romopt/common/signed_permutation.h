#pragma once
// A signed permutation P of ℝⁿ: (P x)[i] = sign[i] · x[index[i]]. The robots' mirror maps about
// the sagittal plane (q, v, u: robot_spec.h) and the mirrored ROM bases (paper Appendix B,
// rom/bases.h) are such maps; ∂(P x)/∂x has only 0 and ±1 entries.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace romopt {

struct SignedPermutation {
  std::vector<int> index;
  std::vector<double> sign;  ///< each +1 or −1

  int size() const { return static_cast<int>(index.size()); }
  Eigen::VectorXd apply(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The dense matrix P = ∂(P x)/∂x.
  Eigen::MatrixXd matrix() const;
  /// True when P·P = I (a mirror must be its own inverse).
  bool is_involution() const;
  /// InputError naming `where` unless `index` is a permutation of 0..n-1 and every sign is ±1.
  void check(const std::string& where) const;
};

}  // namespace romopt
