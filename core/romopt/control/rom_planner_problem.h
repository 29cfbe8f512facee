#pragma once
// The ROM MPC planner's NLP (paper §VII-A, Eq. 16) for a ROM whose embedding is the CoM relative
// to the stance foot (Table I Example 5, the LIP): n_s strides of K knots each, Hermite–Simpson
// collocation of ÿ = Θd φd(y, ẏ) (separated form: the interval midpoints are variables), the
// touchdown map of Eq. 15 between strides, box kinematic limits, and a quadratic cost.
//
// Coordinates. Every stride j has its own frame: origin at its stance foot, x along its heading
// ψ_j, z up. Its state z = (y, ẏ) (CoM − stance foot, CoM velocity, in that frame) is stored in
// ROM coordinates: the ROM is fitted for LEFT support, so for a right-support stride the
// variables are the mirror image (x, −y, z) (paper Appendix B; the same dynamics g serves both).
// The footstep τ_j ∈ ℝ² (where the swing foot lands at the end of stride j, relative to stride
// j's stance foot, in stride j's frame) is stored in the same ROM coordinates, so its lateral
// component is always ≤ −min_step_width (the swing foot lands on the outside of the right side).
//
// Variables, per stride j = 0..n_s−1: z_{j,0..K−1} (K × 6), midpoints z_{j,c,0..K−2}
// ((K−1) × 6), τ_j (2); then the final post-touchdown state z_f (6).
// Constraints, per stride: per interval i (rows 12 i ..): midpoint (6 rows)
//   y_c − (y_i + y_{i+1})/2 − h/8 (ẏ_i − ẏ_{i+1}) = 0,  ẏ_c − (ẏ_i + ẏ_{i+1})/2 − h/8 (g_i − g_{i+1}) = 0,
// Simpson (6 rows)
//   y_{i+1} − y_i − h/6 (ẏ_i + 4 ẏ_c + ẏ_{i+1}) = 0,  ẏ_{i+1} − ẏ_i − h/6 (g_i + 4 g_c + g_{i+1}) = 0;
// then the touchdown (6 rows), with P_j the mirror of stride j (I or diag(1, −1, 1)) and
// R = Rz(ψ_{j+1} − ψ_j):
//   y⁺ − P_{j+1} Rᵀ P_j (y⁻ − [τ_j; s_j·τ_j]) = 0,   ẏ⁺ − P_{j+1} Rᵀ P_j ẏ⁻ − δ = 0
// (Eq. 15 with the CoM re-expressed relative to the new stance foot in the new frame; velocity
// unchanged but for δ, the impact's velocity change, zero by default; s_j the ground's height
// gradient in stride j's frame, so on an incline the new foot is s_j·τ_j higher; zero on flat
// ground). y⁺ is z_{j+1,0} (z_f after the last stride), y⁻ is z_{j,K−1}.
// z_{0,0} is fixed to the measured state (equal bounds).
//
// Cost Σ_r w_r (a_rᵀ x − b_r)², r over: the velocity error ẏ − v_d and the height error y_z − h_d
// at every knot but the fixed one and z_f (or, with a gait to regularize toward, z − z_ref
// there); the footsteps ‖τ‖² (or ‖τ − τ_ref‖²); and the goal: the CoM's
// displacement over the horizon (footsteps plus the final relative position, rotated into
// stride 0's frame) against the commanded velocity integrated along the commanded heading; and
// the terminal relative position (x, y of z_f) against the periodic gait's (which fixes the last
// footstep, otherwise free: no dynamics follow it).
//
// Derivatives: exact sparse Jacobian (the basis' ∂φd/∂z) and exact Lagrangian Hessian (the
// basis' ∇²φd through BasisMotion::dphidot_dx, one call per input direction), lower triangle;
// optionally the Hessian by forward differences of the exact Jacobian (set_fd_hessian).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "romopt/control/walking_fsm.h"
#include "romopt/optim/nlp_problem.h"
#include "romopt/rom/rom.h"

namespace romopt::control {

/// The per-solve data of the planner NLP (everything that may change between solves without
/// changing its structure). Angles in radians, lengths in m, times in s.
struct RomPlannerParameters {
  std::vector<double> durations;   ///< n_s stride durations (the first is the remaining time)
  std::vector<Side> stance;        ///< n_s + 1 stance sides (the last: after the final touchdown)
  std::vector<double> heading;     ///< n_s + 1 frame headings ψ_j (world yaw)
  Eigen::VectorXd z0;              ///< 6: the measured state, ROM coordinates of stride 0
  // Targets, physical (not mirrored) in each stride's own frame.
  double vx = 0.0, vy = 0.0;       ///< commanded velocity
  double height = 0.9;             ///< desired CoM height above the stance foot
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  ///< desired CoM displacement, stride 0's frame
  /// Desired CoM − stance foot (x, y) after the last touchdown, ROM coordinates (the periodic
  /// LIP gait's: half a step behind the new foot, half the step width inside it).
  Eigen::Vector2d terminal = Eigen::Vector2d::Zero();
  /// Regularization toward a gait instead (the ROM's own optimal gait, gait_library.h): the
  /// target of z = (y, ẏ) at every knot, ROM coordinates, 6 × (n_s·K + 1) (knot (j, k) in column
  /// j·K + k, z_f last; the fixed z_{0,0}'s column is unused), weighted by w_z_ref, and the
  /// footstep targets step_ref (n_s). Empty: the command's targets above (ẏ = v_d, y_z = h_d,
  /// τ = 0).
  Eigen::MatrixXd z_ref;
  Eigen::Matrix<double, 6, 1> w_z_ref = Eigen::Matrix<double, 6, 1>::Zero();
  std::vector<Eigen::Vector2d> step_ref;
  /// Added to the CoM velocity at every touchdown, ROM coordinates of the new stride: the
  /// velocity the impact takes (zero: Eq. 15's impact-free touchdown).
  Eigen::Vector3d touchdown_velocity_change = Eigen::Vector3d::Zero();
  // Weights.
  double w_vx = 1.0, w_vy = 0.1, w_vz = 1.0, w_height = 10.0, w_step = 0.01, w_goal = 10.0, w_terminal = 1.0;
  // Bounds (ROM coordinates, left-support convention).
  Eigen::Vector3d com_min{-0.4, -0.5, 0.5}, com_max{0.4, 0.5, 1.3};
  double max_step_x = 0.6, min_step_width = 0.1, max_step_width = 0.6;
  double max_speed = 3.0;  ///< |ẏ_i| bound at every free knot (keeps Ipopt out of wild regions)
  /// n_s ground height gradients (∂z/∂x, ∂z/∂y) in each stride's frame, ROM coordinates (empty:
  /// flat): the footstep τ_j lands s_j·τ_j above the stance foot, so the touchdown lowers y_z by it.
  std::vector<Eigen::Vector2d> ground_slope;
};

class RomPlannerProblem final : public optim::NlpProblem {
 public:
  static constexpr int kNy = 3;
  static constexpr int kNz = 6;

  /// Throws InputError if n_strides < 1, knots_per_stride < 2 or the ROM is not 3-dimensional
  /// with n_τ = 0 (the planner checks the embedding).
  RomPlannerProblem(std::shared_ptr<const rom::Rom> rom, int n_strides, int knots_per_stride,
                    bool exact_hessian = true);
  /// Whether hessian() differentiates the exact Jacobian ∂g/∂z by forward differences at each
  /// dynamics point (6 basis Jacobians per point) instead of the exact ∇²φd (6 basis motion()
  /// calls per point, which also compute unused third derivatives).
  void set_fd_hessian(bool on) { fd_hessian_ = on; }

  /// Sets the per-solve data; asserts the sizes.
  void set_parameters(const RomPlannerParameters& p);
  const RomPlannerParameters& parameters() const { return p_; }

  int n_strides() const { return S_; }
  int knots_per_stride() const { return K_; }
  // Layout.
  int knot(int j, int k) const { return j * stride_vars_ + kNz * k; }                  ///< first index of z_{j,k}
  int midpoint(int j, int i) const { return j * stride_vars_ + kNz * (K_ + i); }       ///< z_{j,c,i}
  int step(int j) const { return j * stride_vars_ + kNz * (2 * K_ - 1); }             ///< τ_j
  int final_knot() const { return S_ * stride_vars_; }
  int stride_vars() const { return stride_vars_; }
  int stride_rows() const { return stride_rows_; }

  /// The mirror P (diagonal ±1 entries) of stance side s.
  static Eigen::Vector3d mirror(Side s) { return s == Side::kLeft ? Eigen::Vector3d(1, 1, 1) : Eigen::Vector3d(1, -1, 1); }

  /// ÿ = Θd φd(z) (ROM coordinates).
  Eigen::Vector3d dynamics(const Eigen::Ref<const Eigen::VectorXd>& z) const;

  // NlpProblem.
  int num_variables() const override { return n_; }
  int num_constraints() const override { return m_; }
  void bounds(optim::VectorRef x_lb, optim::VectorRef x_ub, optim::VectorRef g_lb,
              optim::VectorRef g_ub) const override;
  bool objective(const optim::ConstVectorRef& x, double& f) const override;
  bool gradient(const optim::ConstVectorRef& x, optim::VectorRef grad) const override;
  bool constraints(const optim::ConstVectorRef& x, optim::VectorRef g) const override;
  optim::SparsityPattern jacobian_structure() const override { return jac_pattern_; }
  bool jacobian(const optim::ConstVectorRef& x, optim::VectorRef values) const override;
  bool has_hessian() const override { return exact_hessian_; }
  optim::SparsityPattern hessian_structure() const override { return hess_pattern_; }
  bool hessian(const optim::ConstVectorRef& x, double sigma, const optim::ConstVectorRef& lambda,
               optim::VectorRef values) const override;
  std::string name() const override { return "rom_planner"; }

 private:
  struct Emitter;
  void build_patterns();
  void build_cost();
  // Rows of the cost residual A x − b (dense; the problem is small).
  bool eval_points(const optim::ConstVectorRef& x) const;  // g, G at every dynamics point
  template <class Emit>
  void jacobian_entries(Emit&& emit) const;
  void touchdown_matrix(int j, Eigen::Matrix3d& A) const;
  Eigen::Vector2d slope(int j) const;  // p_.ground_slope[j], zero when not given

  std::shared_ptr<const rom::Rom> rom_;
  int S_, K_;
  bool exact_hessian_;
  bool fd_hessian_ = false;
  int stride_vars_, stride_rows_, n_, m_;
  int n_points_;                  // dynamics points: S·K knots + S·(K−1) midpoints
  std::vector<int> point_var_;    // first variable index of each point
  RomPlannerParameters p_;
  Eigen::MatrixXd A_;             // cost rows × n
  Eigen::VectorXd b_, w_;
  Eigen::MatrixXd H_cost_;        // 2 Aᵀ W A
  optim::SparsityPattern jac_pattern_, hess_pattern_;
  Eigen::MatrixXi jac_index_, hess_index_;  // (row, col) → position in the pattern, −1 if none
  // Evaluation cache.
  mutable Eigen::VectorXd cached_x_;
  mutable bool cache_ok_ = false;
  mutable Eigen::MatrixXd g_;       // 3 × n_points
  mutable std::vector<Eigen::Matrix<double, 3, 6>> G_;
  mutable Eigen::VectorXd phi_;
  mutable Eigen::MatrixXd dphi_;
  mutable rom::BasisMotion motion_;
};

}  // namespace romopt::control
