#pragma once
// One stride of walking as a DIRCON trajectory optimization (Posa, Kuindersma, Tedrake 2016),
// with the reduced-order model embedded as a constraint (paper Eq. 10-11). See docs/trajopt.md.
//
// Decision variables
//   per knot k = 0..N−1:   q_k, v_k, v̇_k, u_k, λ_k (stance contacts, then loop closures), τ_k (ROM input)
//   per interval k:         v̇_c, λ_c (forces at the collocation point), γ_k (DIRCON velocity slack)
//   impact:                 v⁺, Λ (impulse at the swing foot and the loop closures)
// Constraints
//   knot:      M v̇ + h − B u − Jᵀλ = 0; φ(q) = 0, J v = 0, J v̇ + J̇ v = 0 (stance contacts anchored
//              on the ground, loop closures); ‖quat‖ = 1; friction pyramid (μ) and λ_n ≥ 0;
//              optional centre-of-pressure margin; ROM: J_r v̇ + J̇_r v − Θd φd(y, ẏ) − B_r τ = 0
//   interval:  Hermite–Simpson on q (through q̇ = N(q)v; the defect in velocity coordinates with
//              DIRCON's slack: V(q_c, q̇_c) = v_c + J(q_c)ᵀγ) and on v (v̇_c), dynamics at the
//              collocation point with λ_c, friction on λ_c
//   impact:    swing foot on its landing spot at q_{N−1}; M(v⁺ − v⁻) = J_impᵀΛ, J_imp v⁺ = 0
//   task:      half-gait periodicity x₀ = mirror(T⁻¹ x⁺) (T: the stride's rigid motion), pelvis
//              height at knot 0, swing-foot clearance at the middle knot; optionally the
//              swing foot within ±tol of the controller's cubic spline at knots 1..N−2
// Model quantities are evaluated at the normalized quaternion (configuration_map.h), with exact
// analytical Jacobians (multibody/derivatives.h). The Hessian of the Lagrangian
// (walking_hessian.cpp): the cost's and the unit-quaternion rows' exactly, every other nonlinear
// block's by central differences of its exact local Jacobian (docs/trajopt.md).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "romopt/multibody/constraints.h"
#include "romopt/multibody/derivatives.h"
#include "romopt/optim/nlp_problem.h"
#include "romopt/rom/rom.h"
#include "romopt/robot/robot.h"
#include "romopt/trajopt/configuration_map.h"
#include "romopt/trajopt/embedding_signals.h"
#include "romopt/trajopt/task.h"
#include "romopt/trajopt/walking_options.h"

namespace romopt::trajopt {

/// A slice of the decision vector.
struct Range {
  int offset = 0, size = 0;
  Eigen::Map<const Eigen::VectorXd> of(const Eigen::VectorXd& x) const { return {x.data() + offset, size}; }
};

struct WalkingLayout {
  struct Knot {
    Range q, v, vd, u, lambda, tau;
  };
  struct Interval {
    Range vd, lambda, gamma;
  };
  std::vector<Knot> knots;
  std::vector<Interval> intervals;
  Range vplus, impulse;
  int n = 0;
};

/// Where things are on the ground for a task: the stance foot's anchors and the stride's rigid
/// motion T (landing = T applied to the mirror image of the stance foot).
struct StrideGeometry {
  Eigen::Matrix3d R_plane = Eigen::Matrix3d::Identity();  ///< ground frame (z = normal)
  Eigen::Matrix3d R_task = Eigen::Matrix3d::Identity();   ///< T's rotation (about the normal)
  Eigen::Vector3d d = Eigen::Vector3d::Zero();            ///< T's translation
  std::vector<Eigen::Vector3d> stance_anchors, landing_anchors;  ///< per stance/swing point
  Eigen::Vector3d normal() const { return R_plane.col(2); }
};

class WalkingProblem final : public optim::NlpProblem {
 public:
  /// `rom` = nullptr: the full model alone (R1). Otherwise the ROM's embedding is evaluated on
  /// rom->embedding_signals for the stance foot. Throws InputError for inconsistent inputs.
  WalkingProblem(std::shared_ptr<const robot::Robot> robot, const Task& task, const WalkingOptions& options,
                 std::shared_ptr<const rom::Rom> rom = nullptr);
  ~WalkingProblem() override;

  // NlpProblem
  int num_variables() const override { return layout_.n; }
  int num_constraints() const override { return m_; }
  void bounds(optim::VectorRef x_lb, optim::VectorRef x_ub, optim::VectorRef g_lb,
              optim::VectorRef g_ub) const override;
  bool objective(const optim::ConstVectorRef& x, double& f) const override;
  bool gradient(const optim::ConstVectorRef& x, optim::VectorRef grad) const override;
  bool constraints(const optim::ConstVectorRef& x, optim::VectorRef g) const override;
  optim::SparsityPattern jacobian_structure() const override { return pattern_; }
  bool jacobian(const optim::ConstVectorRef& x, optim::VectorRef values) const override;
  bool has_hessian() const override { return true; }
  optim::SparsityPattern hessian_structure() const override { return hess_pattern_; }
  bool hessian(const optim::ConstVectorRef& x, double sigma, const optim::ConstVectorRef& lambda,
               optim::VectorRef values) const override;
  std::string name() const override;

  /// How hessian() differentiates the exact block Jacobians: forward (default: 1 block
  /// evaluation per perturbed column + 1, step ε^(1/2); same iterations as central on every
  /// bench_trajopt solve at half the cost) or central (2 per column, step ε^(1/3), more accurate).
  enum class HessianDifferences { kCentral, kForward };
  void set_hessian_differences(HessianDifferences d) { hess_differences_ = d; }
  HessianDifferences hessian_differences() const { return hess_differences_; }

  /// Threads evaluating the blocks inside constraints(), jacobian() and hessian() (from
  /// WalkingOptions::resolved_threads() at construction). Each block is evaluated on one thread
  /// with its own workspace and written to its own slots; the Hessian's per-block parts are
  /// summed afterwards in block order, so every thread count gives bit-identical values.
  int threads() const { return threads_; }
  void set_threads(int n);

  /// Time spent in hessian() since construction (s) and its number of calls (for benchmarks).
  double hessian_seconds() const { return hess_seconds_; }
  int hessian_calls() const { return hess_calls_; }

  // Introspection
  const robot::Robot& robot() const { return *robot_; }
  const Task& task() const { return task_; }
  const WalkingOptions& options() const { return options_; }
  const rom::Rom* rom() const { return rom_.get(); }
  const WalkingLayout& layout() const { return layout_; }
  const StrideGeometry& geometry() const { return geometry_; }
  int knots() const { return N_; }
  double time_step() const { return h_; }
  int swing_foot() const { return swing_foot_; }
  /// Stance constraint set (contacts anchored, then loop closures), impact and landing sets.
  const multibody::ConstraintSet& stance_set() const { return stance_set_; }
  const multibody::ConstraintSet& impact_set() const { return impact_set_; }
  const EmbeddingSignals* signals() const { return signals_.get(); }

  /// Cost parts at x: "u", "v", "vdot", "regularization" (sum = objective).
  std::vector<std::pair<std::string, double>> cost_parts(const Eigen::VectorXd& x) const;
  /// Name of each constraint block with its first row and row count (for violation reports).
  struct BlockInfo {
    std::string name;
    int row, rows;
  };
  std::vector<BlockInfo> blocks() const;
  /// ROM rows: (first row, rows) per knot (empty without a ROM).
  std::vector<std::pair<int, int>> rom_rows() const;

  /// ∂g/∂θ of the ROM rows (the only rows that depend on θ), as triplets (row, θ index, value),
  /// for the Envelope-Theorem gradient λᵀ ∂g/∂θ.
  std::vector<Eigen::Triplet<double>> rom_parameter_jacobian(const Eigen::VectorXd& x) const;

  struct Block;
  struct Workspace;

 private:
  void build_geometry();
  void build_layout();
  void build_blocks();
  void build_pattern();
  void build_hessian_pattern();
  int block_hessian(Workspace& w, const Block& b, const Eigen::VectorXd& lambda, Eigen::VectorXd& out) const;
  void evaluate(const Eigen::VectorXd& x, bool with_jacobian) const;
  /// f(workspace, block index) for every block, on threads_ threads (dynamic assignment).
  void for_each_block(const std::function<void(Workspace&, int)>& f) const;
  void dynamics_residual(Workspace& w, const Eigen::VectorXd& qh, const Eigen::VectorXd& v, const Eigen::VectorXd& vd,
                         const Eigen::VectorXd& u, const Eigen::VectorXd& lam, bool jac, Eigen::VectorXd& vals) const;
  void eval_block(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  // eval_block per block kind: vals and (with jac) J come zeroed and sized; without jac, J is
  // the workspace's scratch matrix.
  void eval_linear(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
              bool jac) const;
  void eval_dynamics(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
                bool jac) const;
  void eval_kinematics(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
                  bool jac) const;
  void eval_unit_quaternion(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
                       bool jac) const;
  void eval_rom(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
           bool jac) const;
  void eval_collocation(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
                   bool jac) const;
  void eval_collocation_velocity(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
                            bool jac) const;
  void eval_impact(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
              bool jac) const;
  void eval_landing(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
               bool jac) const;
  void eval_clearance(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
                 bool jac) const;
  void eval_swing_spline(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
                    bool jac) const;
  void eval_periodic(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd& J,
                bool jac) const;
  /// A collocation block's collocation point z(x) (its inner block's inputs) and A = ∂z/∂x over
  /// the block's local columns.
  void collocation_point(Workspace& w, const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& z,
                         Eigen::SparseMatrix<double>* A) const;
  int composite_hessian(Workspace& w, const Block& b, const Eigen::VectorXd& lambda, Eigen::VectorXd& out) const;

  std::shared_ptr<const robot::Robot> robot_;
  Task task_;
  WalkingOptions options_;
  std::shared_ptr<const rom::Rom> rom_;
  std::unique_ptr<EmbeddingSignals> signals_;
  ConfigurationMap cmap_;
  int N_ = 0, swing_foot_ = 1;
  double h_ = 0;
  StrideGeometry geometry_;
  multibody::ConstraintSet stance_set_, impact_set_, landing_set_;
  int m_stance_ = 0, m_impact_ = 0, n_stance_contact_rows_ = 0;
  WalkingLayout layout_;
  std::vector<Block> blocks_;
  std::vector<Block> inner_blocks_;  ///< the collocation blocks' F, over z (Block::inner)
  int m_ = 0;
  optim::SparsityPattern pattern_;
  optim::SparsityPattern hess_pattern_;
  struct CostHessianEntry {
    int nnz;
    double value;  ///< ∂²f/∂x_i∂x_j (f is quadratic)
  };
  std::vector<CostHessianEntry> cost_hess_;
  HessianDifferences hess_differences_ = HessianDifferences::kForward;
  mutable double hess_seconds_ = 0;
  mutable int hess_calls_ = 0;
  Eigen::VectorXd g_lb_, g_ub_;
  Eigen::MatrixXd friction_stance_, friction_impact_;  // linear rows on λ (A λ ≥ 0)
  std::vector<int> hip_q_;  // q indices regularized by hip_roll_yaw
  std::unique_ptr<Workspace> ws_;
  int threads_ = 1;
  std::vector<std::unique_ptr<Workspace>> thread_ws_;  ///< threads_ − 1 more workspaces
};

}  // namespace romopt::trajopt
