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
// A basis used as an embedding inside a trajectory optimization also gives motion(): φ, φ̇, φ̈
// and their exact derivatives with respect to x, ẋ and ẍ (third derivatives of φ).
// Evaluation never throws; a feature that is singular at x (e.g. g·y1/y3 at y3 = 0) returns
// inf/NaN, which solvers treat as an evaluation failure.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace romopt::rom {

/// φ, φ̇ = J ẋ, φ̈ = J ẍ + (∂²φ)[ẋ, ẋ] and their exact derivatives (a ROM embedding inside a
/// trajectory optimization needs them). Sizes: vectors size(); matrices size() × input_size().
/// The remaining derivatives follow: ∂φ̇/∂ẋ = ∂φ̈/∂ẍ = J, ∂φ/∂ẋ = ∂φ/∂ẍ = ∂φ̇/∂ẍ = 0.
struct BasisMotion {
  Eigen::VectorXd phi, phidot, phiddot;
  Eigen::MatrixXd J;              ///< ∂φ/∂x = ∂φ̇/∂ẋ = ∂φ̈/∂ẍ
  Eigen::MatrixXd dphidot_dx;     ///< ∂(J ẋ)/∂x  (= ∇²φ[ẋ, ·])
  Eigen::MatrixXd dphiddot_dx;    ///< ∂φ̈/∂x     (third derivatives of φ)
  Eigen::MatrixXd dphiddot_dxdot; ///< ∂φ̈/∂ẋ  (= 2 ∇²φ[ẋ, ·])
  /// Sets every member's size (no allocation when the sizes already match); contents unspecified.
  void resize(int size, int input_size) {
    phi.resize(size);
    phidot.resize(size);
    phiddot.resize(size);
    J.resize(size, input_size);
    dphidot_dx.resize(size, input_size);
    dphiddot_dx.resize(size, input_size);
    dphiddot_dxdot.resize(size, input_size);
  }
};

class Basis {
 public:
  /// Plugins built against another version of this class are refused: bump "basis"'s version in
  /// romopt::plugin::kInterfaces (romopt/plugin/abi.h) on any incompatible change to it.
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

  /// φ, φ̇, φ̈ and their exact derivatives at (x, ẋ, ẍ) (see BasisMotion); resizes `out`, reusing
  /// its storage when the sizes match. Called at every knot of every NLP iteration: the standard
  /// bases implement it without per-call heap allocation (after the first call on a thread).
  /// Default: throws romopt::InputError saying this basis (description()["type"]) cannot be used
  /// as an embedding in trajectory optimization because it does not provide motion derivatives.
  virtual void motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                      const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const;

  /// motion() of the listed features only (`features`: ascending indices into φ): row r of every
  /// member of `out` is feature features[r]'s, so out has features.size() rows. A ROM whose Θe
  /// uses few of its embedding features evaluates only those (rom.h). Default: motion() of all
  /// features, then those rows; the standard bases compute only the listed features.
  virtual void motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                             const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                             BasisMotion& out) const;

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
  /// motion() into a new BasisMotion.
  BasisMotion motion_at(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                        const Eigen::Ref<const Eigen::VectorXd>& xddot) const {
    BasisMotion m;
    motion(x, xdot, xddot, m);
    return m;
  }
  /// description()["features"] as strings.
  std::vector<std::string> feature_names() const {
    return description().at("features").get<std::vector<std::string>>();
  }
};

}  // namespace romopt::rom
