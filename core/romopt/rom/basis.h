#pragma once
// Basis plugin interface (kind "basis"): a vector of features φ(x) of an input vector x, with
// exact derivatives. Reduced-order models are y = Θe φe(q) and ÿ = Θd φd(y, ẏ) + B τ
// (see rom.h and docs/rom.md).
//
// For a trajectory x(t) every basis gives, exactly:
//   φ(x)                                     eval()
//   J(x) = ∂φ/∂x   (size() × input_size())   jacobian()
//   J̇·ẋ = (∂²φ/∂x²)[ẋ, ẋ]                   second_order()
//         i.e. entry k is ẋᵀ ∇²φ_k(x) ẋ, so that φ̈ = J ẍ + J̇ ẋ.
// Evaluation never throws; a feature that is singular at x (e.g. g·y1/y3 at y3 = 0) returns
// inf/NaN, which solvers treat as an evaluation failure.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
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
  /// (∂²φ/∂x²)[ẋ, ẋ]: entry k is ẋᵀ ∇²φ_k(x) ẋ = (d/dt ∂φ/∂x)·ẋ; size() entries.
  virtual void second_order(const Eigen::Ref<const Eigen::VectorXd>& x,
                            const Eigen::Ref<const Eigen::VectorXd>& xdot,
                            Eigen::Ref<Eigen::VectorXd> out) const = 0;
  /// A JSON description of the features for ROM files and people, an object with at least
  /// "type" (string), "input_size", "size" and "features" (one readable name per feature, e.g.
  /// "x0^2*x3"); a monomial basis also lists its "exponents".
  virtual nlohmann::json description() const = 0;

  /// All three at once (override when sharing work pays); any output may be skipped by passing
  /// nullptr.
  virtual void eval_all(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& xdot, Eigen::VectorXd* phi,
                        Eigen::MatrixXd* dphi, Eigen::VectorXd* jdot_xdot) const {
    if (phi) { phi->resize(size()); eval(x, *phi); }
    if (dphi) { dphi->resize(size(), input_size()); jacobian(x, *dphi); }
    if (jdot_xdot) { jdot_xdot->resize(size()); second_order(x, xdot, *jdot_xdot); }
  }

  // Allocating conveniences.
  Eigen::VectorXd values(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    Eigen::VectorXd p(size());
    eval(x, p);
    return p;
  }
  Eigen::MatrixXd jacobian_matrix(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    Eigen::MatrixXd j(size(), input_size());
    jacobian(x, j);
    return j;
  }
  Eigen::VectorXd second_order_term(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& xdot) const {
    Eigen::VectorXd s(size());
    second_order(x, xdot, s);
    return s;
  }
  /// description()["features"] as strings.
  std::vector<std::string> feature_names() const {
    return description().at("features").get<std::vector<std::string>>();
  }
};

}  // namespace romopt::rom
