#pragma once
// Basis plugin interface (kind "basis"): a vector of features φ(x) of an input vector x, with
// exact derivatives. Reduced-order models are y = Θe φe(q) and ÿ = Θd φd(y, ẏ) + B τ.
// Minimal for now; the trajectory-optimization issue adds the second-order terms J̇·q̇ needs.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace romopt::rom {

class Basis {
 public:
  static constexpr const char* kKind = "basis";
  virtual ~Basis() = default;
  /// Length of the input x.
  virtual int input_size() const = 0;
  /// Number of features.
  virtual int size() const = 0;
  /// φ(x), size() entries.
  virtual void eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const = 0;
  /// ∂φ/∂x, size() × input_size().
  virtual void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                        Eigen::Ref<Eigen::MatrixXd> dphi) const = 0;
};

}  // namespace romopt::rom
