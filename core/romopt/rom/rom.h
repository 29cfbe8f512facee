#pragma once
// A reduced-order model (paper Eq. 5/6):
//   embedding  y = Θe φe(q)                       (Θe: n_y × n_φe)
//   dynamics   ÿ = Θd φd(y, ẏ) + B τ              (Θd: n_y × n_φd, B: n_y × n_τ constant)
// φd takes z = (y, ẏ) (input size 2 n_y). The trainable parameters θ are, in this order,
//   θ = [vec_r(Θe); vec_r(Θd)]   (trainable "both")   or   θ = vec_r(Θd)  ("dynamics_only"),
// vec_r being row-major vectorization: Θ(i, j) is element i·cols + j of its block.
//
// ROM files (JSON, schema "romopt.rom/1"; see docs/rom.md):
//   {"schema": "romopt.rom/1", "robot": "cassie", "origin": "free text", "n_y": 3, "n_tau": 0,
//    "trainable": "both" | "dynamics_only",
//    "embedding": {"plugin": ..., "options": {...}, "input_size": .., "size": .., "description": {...}},
//    "dynamics":  {... same ...},
//    "theta_e": [[...n_φe...] × n_y], "theta_d": [[...n_φd...] × n_y], "B": [[...n_τ...] × n_y],
//    "embedding_signals": ["com_rel_stance_foot", "base_height", "joints"]   (optional),
//    "metadata": {...optional, free...}}
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "romopt/rom/bases.h"
#include "romopt/rom/basis.h"

namespace romopt::rom {

enum class Trainable { kBoth, kDynamicsOnly };
const char* to_string(Trainable t);

/// A basis with how to recreate it: its plugin name and options (both saved in ROM files).
struct BasisRef {
  std::string plugin;
  nlohmann::json options = nlohmann::json::object();
  std::shared_ptr<const Basis> basis;
};

/// Creates a basis from (plugin, options); `where` locates it for errors. The default one uses
/// romopt::plugin::Registry::global().
using BasisFactory =
    std::function<std::shared_ptr<const Basis>(const std::string& plugin, const nlohmann::json& options,
                                               const std::string& where)>;
BasisFactory registry_basis_factory();
/// registry_basis_factory()(plugin, options, where) wrapped in a BasisRef.
BasisRef make_basis(const std::string& plugin, const nlohmann::json& options = nlohmann::json::object(),
                    const std::string& where = "");

/// ∂ÿ/∂(y, ẏ, τ, θd) at one point.
struct RomDynamicsDerivatives {
  Eigen::VectorXd ydd;       ///< n_y
  Eigen::VectorXd phi_d;     ///< φd(y, ẏ), n_φd
  Eigen::MatrixXd d_y;       ///< n_y × n_y
  Eigen::MatrixXd d_ydot;    ///< n_y × n_y
  Eigen::MatrixXd d_tau;     ///< n_y × n_τ (= B)
  /// n_y × (n_y·n_φd), columns in vec_r(Θd) order: ∂ÿ_i/∂Θd(i, j) = φd_j, zero elsewhere.
  Eigen::MatrixXd d_theta_d;
};

/// The embedding along a trajectory of q: y, ẏ = J q̇, J = Θe ∂φe/∂q, J̇ q̇ = Θe (∂²φe/∂q²)[q̇, q̇].
struct RomEmbedding {
  Eigen::VectorXd phi_e;      ///< φe(q)
  Eigen::MatrixXd dphi_e;     ///< ∂φe/∂q
  Eigen::VectorXd phi_e_dd;   ///< (∂²φe/∂q²)[q̇, q̇]
  Eigen::VectorXd y, ydot, jdot_qdot;
  Eigen::MatrixXd J;
};

/// The embedding y = Θe φe(s) along a trajectory of the basis input s, for the constraint
/// J s̈ + J̇ ṡ − g(y, ẏ) = 0 of a trajectory optimization: y, ẏ = J ṡ, ÿ_kin = Θe φ̈e = J s̈ + J̇ ṡ
/// and their exact derivatives (each Θe times the basis' BasisMotion matrix). Not listed:
/// ∂ẏ/∂ṡ = ∂ÿ_kin/∂s̈ = J, and ∂y/∂ṡ = ∂y/∂s̈ = ∂ẏ/∂s̈ = 0.
struct RomEmbeddingMotion {
  BasisMotion phi;               ///< φe's motion at (s, ṡ, s̈), of Rom::active_embedding_features() only
  Eigen::VectorXd y, ydot, yddot;  ///< Θe φe, Θe φ̇e, Θe φ̈e (ÿ_kin: ÿ from the kinematics)
  Eigen::MatrixXd J;             ///< ∂y/∂s = ∂ẏ/∂ṡ = ∂ÿ_kin/∂s̈ = Θe ∂φe/∂s   (n_y × n_s)
  Eigen::MatrixXd dydot_ds;      ///< ∂ẏ/∂s = Θe phi.dphidot_dx
  Eigen::MatrixXd dyddot_ds;     ///< ∂ÿ_kin/∂s = Θe phi.dphiddot_dx
  Eigen::MatrixXd dyddot_dsdot;  ///< ∂ÿ_kin/∂ṡ = Θe phi.dphiddot_dxdot
};

class Rom {
 public:
  /// Θe, Θd and B start at zero. Throws InputError if the dynamics basis' input size is not 2 n_y.
  Rom(int n_y, int n_tau, BasisRef embedding, BasisRef dynamics, Trainable trainable = Trainable::kBoth);

  int n_y() const { return n_y_; }
  int n_tau() const { return n_tau_; }
  int n_phi_e() const { return embedding_.basis->size(); }
  int n_phi_d() const { return dynamics_.basis->size(); }
  int n_q() const { return embedding_.basis->input_size(); }
  const BasisRef& embedding_basis() const { return embedding_; }
  const BasisRef& dynamics_basis() const { return dynamics_; }
  Trainable trainable() const { return trainable_; }
  void set_trainable(Trainable t) { trainable_ = t; }

  const Eigen::MatrixXd& theta_e() const { return theta_e_; }
  const Eigen::MatrixXd& theta_d() const { return theta_d_; }
  const Eigen::MatrixXd& B() const { return B_; }
  /// Asserts the shape (n_y × n_φe, n_y × n_φd, n_y × n_τ).
  void set_theta_e(const Eigen::MatrixXd& m);
  void set_theta_d(const Eigen::MatrixXd& m);
  void set_B(const Eigen::MatrixXd& m);

  // θ: the trainable parameters (see the file comment for the order).
  int n_theta() const;
  Eigen::VectorXd theta() const;
  void set_theta(const Eigen::Ref<const Eigen::VectorXd>& theta);
  /// Index of Θe(i, j) in θ, or -1 when Θe is not trainable.
  int theta_e_index(int i, int j) const;
  /// Index of Θd(i, j) in θ.
  int theta_d_index(int i, int j) const;

  /// The embedding features with a nonzero column in Θe, ascending: the only ones y depends on,
  /// and the only ones embed_motion() evaluates (an Example 5 ROM keeps the LIP's Θe, which uses 3
  /// of its 2384 order-4 features). Kept current by every setter of Θe.
  const std::vector<int>& active_embedding_features() const { return active_e_; }

  /// Index of the feature named `name` (Basis::feature_names) in φe / φd; -1 if none.
  int embedding_feature(const std::string& name) const;
  int dynamics_feature(const std::string& name) const;

  // Evaluation.
  /// y = Θe φe.
  Eigen::VectorXd y_from_features(const Eigen::Ref<const Eigen::VectorXd>& phi_e) const { return theta_e_ * phi_e; }
  /// y = Θe φe(q).
  Eigen::VectorXd y(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// y, ẏ, J, J̇q̇ at (q, q̇); q̇ is the derivative of the basis input (map a floating base's v
  /// to q̇ before calling).
  RomEmbedding embed(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot) const;
  /// y, ẏ, ÿ_kin = Θe φ̈e(s, ṡ, s̈) and their derivatives (RomEmbeddingMotion) through the
  /// embedding basis' motion(); throws InputError if that basis provides none. The first form
  /// reuses `out`'s storage (for use at every knot of every NLP iteration).
  void embed_motion(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& sdot,
                    const Eigen::Ref<const Eigen::VectorXd>& sddot, RomEmbeddingMotion& out) const;
  RomEmbeddingMotion embed_motion(const Eigen::Ref<const Eigen::VectorXd>& s,
                                  const Eigen::Ref<const Eigen::VectorXd>& sdot,
                                  const Eigen::Ref<const Eigen::VectorXd>& sddot) const;
  /// ÿ = Θd φd(y, ẏ) + B τ.
  Eigen::VectorXd ydd(const Eigen::Ref<const Eigen::VectorXd>& y, const Eigen::Ref<const Eigen::VectorXd>& ydot,
                      const Eigen::Ref<const Eigen::VectorXd>& tau) const;
  RomDynamicsDerivatives ydd_derivatives(const Eigen::Ref<const Eigen::VectorXd>& y,
                                         const Eigen::Ref<const Eigen::VectorXd>& ydot,
                                         const Eigen::Ref<const Eigen::VectorXd>& tau) const;

  /// The mirrored ROM for the other support side (paper Appendix B): embedding φe(M q) (a
  /// MirroredBasis), the same Θe, Θd and B, so y_m = r(M q), J_m = J(M q) ∂M/∂q and the same g.
  /// Evaluation only: save the original, not the mirror (its description would not match the
  /// plugin on load).
  Rom mirrored(const SignedPermutation& mirror) const;

  // Files.
  /// Free-text metadata saved with the model.
  std::string robot;
  std::string origin;
  /// What the embedding basis' input s is on a robot: named robot signals in order
  /// (trajopt/embedding_signals.h: "com_rel_stance_foot", "base_position", "base_height",
  /// "joints", "q"); empty = q itself. Saved as "embedding_signals".
  std::vector<std::string> embedding_signals;
  nlohmann::json metadata = nlohmann::json::object();

  nlohmann::json to_json() const;
  /// Recreates the bases through `factory` and checks that their sizes and descriptions match the
  /// file. Throws InputError naming `source` and the JSON pointer of the problem.
  static Rom from_json(const nlohmann::json& j, const std::string& source = "rom",
                       const BasisFactory& factory = registry_basis_factory());
  /// Written atomically (romopt::io::write_json_atomic).
  void save(const std::string& path) const;
  static Rom load(const std::string& path, const BasisFactory& factory = registry_basis_factory());

  static constexpr const char* kSchema = "romopt.rom/1";

 private:
  int n_y_, n_tau_;
  BasisRef embedding_, dynamics_;
  Trainable trainable_;
  Eigen::MatrixXd theta_e_, theta_d_, B_;
  std::vector<int> active_e_;        ///< active_embedding_features()
  Eigen::MatrixXd theta_e_active_;   ///< Θe's columns active_e_
  void update_active_embedding();
};

}  // namespace romopt::rom
