#pragma once
// The standard bases, implemented in core so that plugins (plugins/bases/*), tests and other
// areas share one implementation. The plugins `monomial`, `trigonometric`, `composite` and
// `lip_dynamics` are thin wrappers around these classes. See docs/rom.md for the exact feature
// families and their order.
#include <array>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "romopt/common/signed_permutation.h"
#include "romopt/rom/basis.h"

namespace romopt::rom {

namespace internal {
/// Monomials u^e of n variables, given as a list of exponent vectors, with exact value, gradient,
/// second-order term and motion derivatives.
class MonomialSet {
 public:
  MonomialSet() = default;
  /// Every exponent vector of `nvars` variables with total degree ≤ order, degree ascending and,
  /// within a degree, in descending lexicographic order of the exponent vector (for (a, b):
  /// 1, a, b, a², ab, b², a³, ...). `keep`, if given, filters the vectors.
  static std::vector<std::vector<int>> graded(int nvars, int order,
                                              bool (*keep)(const std::vector<int>&) = nullptr);
  MonomialSet(int nvars, std::vector<std::vector<int>> exponents);
  int nvars() const { return nvars_; }
  int size() const { return static_cast<int>(exponents_.size()); }
  const std::vector<std::vector<int>>& exponents() const { return exponents_; }
  void eval(const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> phi) const;
  /// size() × nvars().
  void gradient(const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::MatrixXd> g) const;
  /// Entry k: u̇ᵀ ∇²m_k(u) u̇.
  void second_order(const Eigen::Ref<const Eigen::VectorXd>& u,
                    const Eigen::Ref<const Eigen::VectorXd>& udot, Eigen::Ref<Eigen::VectorXd> out) const;
  /// The motion (see BasisMotion) of m_k(u(x)) along (x, ẋ, ẍ), where each variable is a smooth
  /// function of one input, u_i = w_i(x[col[i]]), given by w[i] = (w_i, w_i', w_i'', w_i''') at
  /// x[col[i]] (a plain monomial of x[col[i]]: (x[col[i]], 1, 0, 0)). Several variables may share
  /// an input (sin and cos of one angle). Sizes out to size() × xdot.size(); ẋ, ẍ are the full
  /// input's. Powers are computed once per call; no heap allocation after a thread's first call.
  /// `features` (ascending; null: all): only those monomials, one row each (Basis::motion_subset).
  void motion(std::span<const std::array<double, 4>> w, std::span<const int> col,
              const Eigen::Ref<const Eigen::VectorXd>& xdot, const Eigen::Ref<const Eigen::VectorXd>& xddot,
              BasisMotion& out, const std::vector<int>* features = nullptr) const;
  /// "a^2*b" from variable names; "1" for the constant.
  std::string name(int k, const std::vector<std::string>& var_names) const;

 private:
  void powers(const Eigen::Ref<const Eigen::VectorXd>& u, std::vector<double>& p) const;
  int nvars_ = 0;
  int max_exp_ = 0;
  int max_terms_ = 0;  // most variables in one monomial
  std::vector<std::vector<int>> exponents_;
  std::vector<std::vector<std::pair<int, int>>> terms_;  // (variable, exponent>0) per monomial
};
}  // namespace internal

/// Which inputs a basis uses: x[indices[k]] for k = 0..n-1 (all of x, in order, when empty).
/// Throws InputError (naming `where`) for indices out of [0, input_size) or repeated.
std::vector<int> checked_indices(int input_size, const std::vector<int>& indices, const std::string& where);

/// All monomials of total degree ≤ order in the chosen variables v = x[indices], the constant
/// included, in MonomialSet::graded order. Count: C(n + order, order).
class MonomialBasis final : public Basis {
 public:
  /// `names`: a name per chosen variable for the feature names (default "x<index>").
  MonomialBasis(int input_size, int order, std::vector<int> indices = {},
                std::vector<std::string> names = {});
  int input_size() const override { return input_size_; }
  int size() const override { return set_.size(); }
  void eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const override;
  void second_order(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                    Eigen::Ref<Eigen::VectorXd> out) const override;
  void motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
              const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const override;
  void motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                     const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                     BasisMotion& out) const override;
  nlohmann::json description() const override;
  int order() const { return order_; }
  const std::vector<int>& indices() const { return indices_; }
  const std::vector<std::vector<int>>& exponents() const { return set_.exponents(); }

 private:
  void motion_rows(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                   const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out,
                   const std::vector<int>* features) const;
  Eigen::VectorXd select(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  int input_size_, order_;
  std::vector<int> indices_;
  std::vector<std::string> names_;
  internal::MonomialSet set_;
};

/// Trigonometric monomials of the chosen variables v = x[indices]:
///   Π_k sin^{a_k}(v_k) cos^{b_k}(v_k),  Σ_k (a_k + b_k) ≤ order,
/// with b_k ∈ {0, 1} when `independent` (the default: sin² + cos² = 1 makes higher powers of cos
/// linearly dependent on the others, and these features span all trigonometric polynomials of
/// degree ≤ order), any b_k ≥ 0 otherwise. The constant is included. Order: MonomialSet::graded
/// over the variables (sin v_0, cos v_0, sin v_1, cos v_1, ...), filtered.
class TrigonometricBasis final : public Basis {
 public:
  TrigonometricBasis(int input_size, int order, std::vector<int> indices = {}, bool independent = true,
                     std::vector<std::string> names = {});
  int input_size() const override { return input_size_; }
  int size() const override { return set_.size(); }
  void eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const override;
  void second_order(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                    Eigen::Ref<Eigen::VectorXd> out) const override;
  void motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
              const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const override;
  void motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                     const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                     BasisMotion& out) const override;
  nlohmann::json description() const override;

 private:
  void motion_rows(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                   const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out,
                   const std::vector<int>* features) const;
  Eigen::VectorXd trig(const Eigen::Ref<const Eigen::VectorXd>& x) const;  // (s0, c0, s1, c1, ...)
  int input_size_, order_;
  bool independent_;
  std::vector<int> indices_;
  std::vector<int> cols_;  // the input of each set variable (sin v_k, cos v_k): indices_[k] twice
  std::vector<std::string> names_;
  internal::MonomialSet set_;
};

/// The features of the LIP dynamics, input z = (y, ẏ):
///   3D (input size 6): [g·y1/y3, g·y2/y3];   2D (input size 4, y = (x, z)): [g·y1/y2].
/// Singular where the height (y3, resp. y2) is 0.
class LipDynamicsBasis final : public Basis {
 public:
  explicit LipDynamicsBasis(int dimension = 3, double gravity = 9.80665);
  int input_size() const override { return 2 * dim_; }
  int size() const override { return dim_ - 1; }
  void eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const override;
  void second_order(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                    Eigen::Ref<Eigen::VectorXd> out) const override;
  void motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
              const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const override;
  nlohmann::json description() const override;
  int dimension() const { return dim_; }
  double gravity() const { return g_; }

 private:
  int dim_;
  double g_;
};

/// The concatenation [φ_1; φ_2; ...] of bases with the same input size.
class CompositeBasis final : public Basis {
 public:
  struct Part {
    std::shared_ptr<const Basis> basis;
    std::string plugin;                                   ///< for the description; may be ""
    nlohmann::json options = nlohmann::json::object();    ///< for the description
  };
  /// Throws InputError if `parts` is empty or the input sizes differ.
  explicit CompositeBasis(std::vector<Part> parts);
  int input_size() const override { return input_size_; }
  int size() const override { return size_; }
  void eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const override;
  void second_order(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                    Eigen::Ref<Eigen::VectorXd> out) const override;
  /// The parts' motions stacked.
  void motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
              const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const override;
  void motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                     const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                     BasisMotion& out) const override;
  /// {"type": "composite", "parts": [{"plugin", "options", "offset", "size", "description"}...],
  ///  "features": [...]} where each part's features are prefixed "<type>:" (its description's
  ///  "type", e.g. "lip_dynamics:g*y1/y3"), or "<type>#<part index>:" when that type occurs twice.
  nlohmann::json description() const override;
  const std::vector<Part>& parts() const { return parts_; }
  /// First feature index of part i.
  int offset(int i) const { return offsets_[i]; }

 private:
  std::vector<Part> parts_;
  std::vector<int> offsets_;
  int input_size_ = 0, size_ = 0;
};

/// The robot's mirror map about its sagittal plane (paper Appendix B) on a basis' input: a signed
/// permutation M, (M x)[i] = sign[i] · x[index[i]] (common/signed_permutation.h).
using romopt::SignedPermutation;

/// φ_m(x) = φ(M x): J_m = J(M x) M, and the second-order term is (∂²φ)(M x)[M ẋ, M ẋ]. With φ the
/// embedding basis of a left-support ROM, this is the mirrored ROM's embedding (same Θ, same g).
class MirroredBasis final : public Basis {
 public:
  /// Throws InputError if M is not a signed permutation of the basis' input.
  MirroredBasis(std::shared_ptr<const Basis> basis, SignedPermutation mirror);
  int input_size() const override { return basis_->input_size(); }
  int size() const override { return basis_->size(); }
  void eval(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> phi) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> dphi) const override;
  void second_order(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                    Eigen::Ref<Eigen::VectorXd> out) const override;
  /// The original's motion at (M x, M ẋ, M ẍ), each derivative matrix times M on the right.
  void motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
              const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out) const override;
  void motion_subset(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                     const Eigen::Ref<const Eigen::VectorXd>& xddot, const std::vector<int>& features,
                     BasisMotion& out) const override;
  /// {"type": "mirrored", "index", "sign", "basis": <the original's description>, "features"}.
  nlohmann::json description() const override;
  const SignedPermutation& mirror() const { return mirror_; }

 private:
  void motion_rows(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xdot,
                   const Eigen::Ref<const Eigen::VectorXd>& xddot, BasisMotion& out,
                   const std::vector<int>* features) const;
  std::shared_ptr<const Basis> basis_;
  SignedPermutation mirror_;
};

}  // namespace romopt::rom
