#pragma once
// The general-ROM planner's NLP (paper §IX "MPC for a General ROM", Eq. (rom_planning_trajopt_
// mixed_with_FoM)): n_s strides of a ROM with ANY embedding y = r(q) = Θe φe(s(q)) (trained
// embeddings, n_τ > 0, any basis), joined at every touchdown by the full robot's pre- and
// post-impact states and its impact map, so that the plan has a physical meaning the ROM alone
// does not give it (the footsteps, the swing hip yaw and toe come from the full states).
//
// Frames. Everything is in one planning frame (the caller's: e.g. origin at the current stance
// foot, x along its heading). Stride j has its own frame F_j = (origin o_j, yaw ψ_j) given as a
// parameter, and its ROM state is the embedding evaluated in that frame on its stance side: for a
// left-support stride r_j(q) = Θe φe(s(F_j⁻¹ q)), for a right-support one the mirrored signals
// s(M F_j⁻¹ q) (paper Appendix B), so ROM coordinates are always the ROM's own left-support ones.
// F_j⁻¹ moves the floating base (p → R_zᵀ(p − o), R → R_zᵀ R); with the base velocity in base
// axes this is the identity on tangent vectors and velocities, so the signals' derivatives serve
// unchanged. o_j matters only to signals that are not relative (base_position, base_height).
//
// Variables, per stride j = 0..n_s−1 (in this order): the knots z_{j,0..K−1} (2 n_y each), the
// interval midpoints z_{j,c,0..K−2} (2 n_y), the ROM input τ at the knots then at the midpoints
// (n_τ each, none for n_τ = 0); then its touchdown: q_j (n_q), v⁻_j, v⁺_j (n_v each) and the
// impulse Λ_j (the landing foot's contact rows and the loop closures). With later guard slacks,
// after all strides, per touchdown j ≥ 1: s⁺ then s⁻, one of each per landing point.
//
// Constraints, per stride: Hermite–Simpson collocation of ÿ = Θd φd(y, ẏ) + B τ as in
// rom_planner_problem.h (midpoint 2 n_y rows, Simpson 2 n_y rows per interval); per touchdown j:
//   pre-impact    z_{j,K−1} − (r_j(q_j), ∂r_j/∂q · q̇⁻_j)                   2 n_y
//   post-impact   z_{j+1,0} − (r_{j+1}(q_j), ∂r_{j+1}/∂q · q̇⁺_j + Δẏ)  (j < n_s−1)  2 n_y
//                 (Δẏ: the parameters' post_impact_velocity_change, zero by default)
//   impact map    M(q_j)(v⁺ − v⁻) − J_Lᵀ Λ,  J_L v⁺                        n_v + m_L
//   stance fixed  J_S(q_j) v⁻ (stance foot + loops), and the stance foot's points at q_j where
//                 they were: the measured foot for j = 0, the landing at q_{j−1} after that
//   guard         n · p − d for each landing point (the landing foot on the ground plane);
//                 with later guard slacks, n · p − d − (s⁺ − s⁻) for touchdowns j ≥ 1, s± ≥ 0
//                 costed w (s⁺ + s⁻): an exact (L1) penalty (see the constructor)
//   kinematics    loop closures φ(q_j), ‖quat‖² − 1, the lateral foot distance in F_j
//                 (ROM coordinates: the landing foot on the outside, within [min, max] width);
//                 the joint limits are bounds
// with J_L the landing foot's contacts plus the loop closures (a line foot's second point drops
// the world axis along the line, WalkingProblem's rule), J_S the stance foot's.
// z_{0,0} is fixed to the embedding of the measured full state (x₀ of the paper, equal bounds).
//
// Cost: Σ_i w_i (x_i − x_ref,i)² (+ the slacks' linear w (s⁺ + s⁻)), diagonal over the whole
// decision vector: ‖Z − Z_reg‖² (knots),
// ‖Τ‖², ‖X − X_reg‖² (q, v⁻, v⁺ of every touchdown) and a small ‖Λ‖²; X_reg carries the goal
// (the base and feet where the commanded gait puts them).
//
// Derivatives: an exact dense-block Jacobian (the signals' and the embedding's derivatives, the
// multibody library's RNEA and constraint derivatives). Hessian: none (the solver's
// quasi-Newton), or with set_cost_hessian(true) the cost's exact 2W alone, the constraints'
// curvature left out (a Gauss–Newton-like SQP: a constant, diagonal Hessian).
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "romopt/control/walking_fsm.h"
#include "romopt/multibody/constraints.h"
#include "romopt/multibody/derivatives.h"
#include "romopt/optim/nlp_problem.h"
#include "romopt/robot/robot.h"
#include "romopt/rom/rom.h"
#include "romopt/trajopt/configuration_map.h"
#include "romopt/trajopt/embedding_signals.h"

namespace romopt::trajopt {

/// The index of the first foot of `spec` whose name contains `side` ("left", "right"), or −1.
int foot_named(const robot::RobotSpec& spec, const std::string& side);

/// F⁻¹ q for a frame F = (origin o, yaw ψ): the floating base of `q` (unit quaternion) moved
/// into the frame, p → R_z(ψ)ᵀ(p − o), R → R_z(ψ)ᵀ R.
Eigen::VectorXd configuration_in_frame(const Eigen::VectorXd& q, const Eigen::Vector3d& origin, double yaw);

struct HybridPlannerParameters {
  std::vector<double> durations;        ///< n_s stride durations [s]
  std::vector<control::Side> stance;    ///< n_s + 1 stance sides (the last: after the final touchdown)
  std::vector<double> heading;          ///< n_s + 1 frame yaws ψ_j in the planning frame
  std::vector<Eigen::Vector3d> origin;  ///< n_s + 1 frame origins o_j (the stance feet, predicted)
  Eigen::VectorXd q0, v0;               ///< the measured full state (planning frame)
  /// 0: the first knot is the embedding of (q0, v0) (equal bounds, the paper's x₀ constraint).
  /// > 0: its y is, and its ẏ costs this weight times ‖ẏ − ṙ(q0, v0)‖² instead: a measured
  /// velocity that jolts for a few milliseconds (a contact released, sensor noise) bends the
  /// plan's start instead of making the NLP infeasible within the stride's rest.
  double first_velocity_weight = 0.0;
  Eigen::Vector3d ground_normal = Eigen::Vector3d::UnitZ();  ///< the ground plane n·p = d
  double ground_offset = 0.0;
  /// n_s planes (n, d) or empty: the plane touchdown j's landing foot lands on (its guard); empty,
  /// every touchdown lands on the ground plane above. The terrain under each predicted footstep,
  /// so that a slope ahead is in the plan before the stance foot reaches it.
  std::vector<Eigen::Vector3d> landing_normal;
  std::vector<double> landing_offset;
  // Regularization targets and weights.
  Eigen::MatrixXd z_reg;                ///< 2 n_y × (n_s·K), knot (j, k) in column j·K + k
  Eigen::VectorXd w_z;                  ///< 2 n_y
  double w_tau = 1e-2;                  ///< on τ² at every point
  std::vector<Eigen::VectorXd> q_reg, vm_reg, vp_reg;  ///< n_s each (planning frame)
  Eigen::VectorXd w_q, w_v;             ///< n_q (raw coordinates), n_v
  double w_impulse = 1e-4;              ///< on Λ²
  double min_step_width = 0.1, max_step_width = 0.6;  ///< lateral distance of the feet [m]
  /// On the later guard slacks, w (s⁺ + s⁻) (a problem built with them; > 0 there).
  double guard_slack_weight = 0.0;
  /// n_y or empty (none): added to the post-impact ROM velocity ∂r/∂q·q̇⁺ of every touchdown, in
  /// ROM coordinates. A correction of the rigid impact map for what the real touchdown loses
  /// beyond it (a foot that lands early, the stance blend), learned in closed loop by rom_mpc's
  /// impact_adaptation.
  Eigen::VectorXd post_impact_velocity_change;
};

class HybridPlannerProblem final : public optim::NlpProblem {
 public:
  /// `signals`: the ROM's embedding signals (its file's embedding_signals). Throws InputError
  /// unless the robot has a floating base and two feet named "left"/"right", the ROM's embedding
  /// takes the signals' size, n_strides ≥ 1 and knots_per_stride ≥ 2.
  /// `later_guard_slacks`: the guards of touchdowns j ≥ 1 elastic (per landing point a violation
  /// s⁺ − s⁻, s± ≥ 0, costed guard_slack_weight · (s⁺ + s⁻): an exact penalty, so that the slacks
  /// stay zero wherever the guard can be met with multipliers below the weight). Only the first
  /// touchdown is the footstep the robot takes; a later one on a plane the horizon cannot reach
  /// otherwise leaves the whole plan infeasible.
  HybridPlannerProblem(std::shared_ptr<const robot::Robot> robot, std::shared_ptr<const rom::Rom> rom,
                       const std::vector<std::string>& signals, int n_strides, int knots_per_stride,
                       bool later_guard_slacks = false);

  /// Sets the per-solve data; throws InputError for wrong sizes or non-finite values.
  void set_parameters(const HybridPlannerParameters& p);
  const HybridPlannerParameters& parameters() const { return p_; }
  /// z_{0,0}: the embedding of the measured full state (its bounds fix it).
  const Eigen::VectorXd& first_knot() const { return z00_; }

  int n_strides() const { return S_; }
  int knots_per_stride() const { return K_; }
  int n_y() const { return ny_; }
  int n_tau() const { return nt_; }
  int impulse_size() const { return m_land_; }
  // Layout (first index of each variable).
  int knot(int j, int k) const { return j * block_ + nz_ * k; }
  int midpoint(int j, int i) const { return j * block_ + nz_ * (K_ + i); }
  int tau(int j, int point) const { return j * block_ + nz_ * (2 * K_ - 1) + nt_ * point; }  ///< knots, then midpoints
  int td_q(int j) const { return j * block_ + rom_vars_; }
  int td_vm(int j) const { return td_q(j) + nq_; }
  int td_vp(int j) const { return td_vm(j) + nv_; }
  int td_impulse(int j) const { return td_vp(j) + nv_; }
  int foot(control::Side s) const { return s == control::Side::kLeft ? left_foot_ : right_foot_; }
  /// The first of touchdown j's guard slacks, s⁺ (n_pts) then s⁻ (n_pts) (j ≥ 1; −1: hard).
  int guard_slack(int j) const { return slacks_ && j >= 1 ? S_ * block_ + 2 * (j - 1) * n_pts_ : -1; }

  /// (r_j(q), ṙ_j(q, v)) of frame j on side `side`, with the Jacobians w.r.t. raw q (2 n_y × n_q)
  /// and v (2 n_y × n_v) when given.
  void embed(int frame, control::Side side, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& z,
             Eigen::MatrixXd* dq = nullptr, Eigen::MatrixXd* dv = nullptr) const;
  /// Constraint multipliers moved one stride earlier (a warm start after a stance change): each
  /// block of stride/touchdown j gets the multipliers of the same block of j + 1; blocks without
  /// a successor get zeros.
  Eigen::VectorXd shift_constraint_duals(const Eigen::VectorXd& lambda) const;
  /// Where x violates the problem most, e.g. for a planner failure's message and statistics.
  struct Violation {
    double size = 0;     ///< by how much, in the row's or the variable's units (NaN: non-finite constraints)
    std::string what;    ///< the constraint kind ("impact map", ...) or "the bound of q[10]", ...; "nothing"
    int stride = -1;     ///< its stride/touchdown j (-1: none)
    int row = -1;        ///< its row within the constraint block (-1: a bound, or none)
    /// "<size> in <what> (stride/touchdown j[, row r])"
    std::string text() const;
  };
  Violation worst_violation(const Eigen::VectorXd& x) const;
  /// Mean of a foot's contact points at q (planning frame).
  Eigen::Vector3d foot_centre(int foot, const Eigen::VectorXd& q) const;
  /// ÿ = g(y, ẏ, τ).
  Eigen::VectorXd dynamics(const Eigen::VectorXd& z, const Eigen::VectorXd& tau) const;

  // NlpProblem.
  int num_variables() const override { return n_; }
  int num_constraints() const override { return m_; }
  void bounds(optim::VectorRef x_lb, optim::VectorRef x_ub, optim::VectorRef g_lb,
              optim::VectorRef g_ub) const override;
  bool objective(const optim::ConstVectorRef& x, double& f) const override;
  bool gradient(const optim::ConstVectorRef& x, optim::VectorRef grad) const override;
  bool constraints(const optim::ConstVectorRef& x, optim::VectorRef g) const override;
  optim::SparsityPattern jacobian_structure() const override { return pattern_; }
  bool jacobian(const optim::ConstVectorRef& x, optim::VectorRef values) const override;
  bool has_hessian() const override { return cost_hessian_; }
  optim::SparsityPattern hessian_structure() const override;
  bool hessian(const optim::ConstVectorRef& x, double sigma, const optim::ConstVectorRef& lambda,
               optim::VectorRef values) const override;
  /// `damping` δ ≥ 0 is added to every diagonal entry (2σW + δI): a Levenberg–Marquardt-like
  /// stand-in for the constraints' curvature the cost Hessian leaves out. Without it the iteration
  /// can cycle where that curvature is large (the impact map is bilinear in q and (v, Λ), whose
  /// weights are small) and stop at the iteration limit with the violation oscillating.
  void set_cost_hessian(bool on, double damping = 0.0) {
    cost_hessian_ = on;
    hessian_damping_ = damping;
  }
  std::string name() const override { return "hybrid_rom_planner"; }

 private:
  enum class Kind { kCollocation, kPre, kPost, kImpact, kStanceVelocity, kStancePosition, kGuard, kLoops, kQuat, kWidth };
  struct Block {
    Kind kind;
    int j = 0, i = 0;  ///< stride / touchdown, interval
    int row = 0, rows = 0;
    std::vector<std::pair<int, int>> inputs;  ///< (first variable, size)
    int cols = 0, nnz_offset = 0;
  };
  void add(Kind kind, int j, int i, int rows, std::vector<std::pair<int, int>> inputs);
  /// vals (b.rows) and, with J, the dense Jacobian over the block's inputs (rows × cols).
  void eval(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  // eval per block kind: vals and J come zeroed and sized.
  void eval_collocation(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  void eval_embedding(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  void eval_impact_map(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  void eval_stance_velocity(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  void eval_stance_position(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  void eval_guard(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  void eval_loops(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  void eval_unit_quaternion(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  void eval_legs_apart(const Block& b, const Eigen::VectorXd& x, Eigen::VectorXd& vals, Eigen::MatrixXd* J) const;
  multibody::ConstraintSet foot_set(int foot, double heading, bool loops) const;
  /// Contact-row positions of a foot's set at q (the rows of foot_set without loops) and their
  /// tangent Jacobian.
  void foot_rows(const multibody::ConstraintSet& set, const Eigen::VectorXd& qh, Eigen::VectorXd& p,
                 Eigen::MatrixXd* J) const;

  std::shared_ptr<const robot::Robot> robot_;
  std::shared_ptr<const rom::Rom> rom_;
  ConfigurationMap cmap_;
  EmbeddingSignals signals_left_, signals_right_;
  int S_, K_, ny_, nz_, nt_, nq_, nv_;
  int left_foot_ = -1, right_foot_ = -1;
  int m_land_ = 0, m_stance_ = 0, n_loops_ = 0, n_pts_ = 0;
  bool slacks_ = false;
  int rom_vars_ = 0, block_ = 0, n_ = 0, m_ = 0;
  bool cost_hessian_ = false;
  double hessian_damping_ = 0.0;
  std::vector<Block> blocks_;
  optim::SparsityPattern pattern_;
  HybridPlannerParameters p_;
  Eigen::VectorXd z00_;                                   ///< the fixed first knot
  std::vector<multibody::ConstraintSet> stance_sets_, land_sets_;  ///< per touchdown (with loops)
  std::vector<multibody::ConstraintSet> stance_pos_sets_;           ///< per touchdown, contacts only
  Eigen::VectorXd stance_anchor0_;                        ///< stride 0's stance rows at q0
  Eigen::VectorXd w_, xref_, lin_;                        ///< the diagonal cost, its linear part
  multibody::ConstraintSet loops_;
  // Workspace.
  mutable multibody::Data<double> data_;
  mutable multibody::DerivativeWorkspace dws_;
  mutable multibody::ConstraintDerivatives cd_;
  mutable SignalMotion sm_;
  mutable rom::RomEmbeddingMotion em_;
};

}  // namespace romopt::trajopt
