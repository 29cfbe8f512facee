#pragma once
// The general-ROM planner (paper §IX "MPC for a General ROM"): from the measured full state,
// plan n_s strides of any ROM joined by the full robot's touchdown states
// (hybrid_planner_problem.h), regularized toward the ROM's own optimal gait interpolated at the
// commanded task from its gait library (Z_reg from the gait's ROM output, X_reg from its
// touchdown states placed along the commanded path, the goal), and solved by an `nlp_solver`
// plugin, warm-started from the previous plan.
//
//   HybridPlanner planner(robot, rom, library, HybridPlannerOptions{});  // InputError: unusable library
//   HybridPlannerInput in;  in.q = q;  in.v = v;  in.stance = Side::kLeft;  in.time_in_stride = t;
//   in.stance_heading = yaw;  in.command = {0.5, 0, 0.0};
//   HybridPlan plan;  optim::NlpResult r = planner.plan(in, plan);
//   plan.footstep(0)                       // where the swing foot lands (world), from q⁻ of touchdown 0
//
// Everything is in world coordinates; the ROM states are in each stride's frame (ROM coordinates).
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/control/gait_library.h"
#include "romopt/control/rom_planner.h"
#include "romopt/control/walking_fsm.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/trajopt/hybrid_planner_problem.h"

namespace romopt::trajopt {

struct HybridPlannerOptions {
  int n_strides = 2;
  int knots_per_stride = 4;
  double stride_duration = 0.35;  ///< must match the gait library's within 1 %
  double min_first_stride = 0.02; ///< the first stride lasts the rest of the current one, at least this [s]
  /// On z − Z_reg at every free knot, per ROM coordinate (empty: 1 and 0.1 for each; for a
  /// 3-dimensional ROM (1, 1, 10) and (0.1, 0.1, 1): the height held harder. Unlike the CoM
  /// planner's gait weights the lateral coordinate is regularized too: the footstep is not a
  /// variable here, and the lateral knots after a touchdown are what place the landing foot
  /// (with 0 the steps widen to twice the gait's, docs/control.md).
  std::vector<double> w_y, w_ydot;
  double w_tau = 1e-2;
  double w_base_xy = 10.0;   ///< on the touchdown base position (x, y) − X_reg's: the goal
  /// Where X_reg puts the base (x, y) at each touchdown: "command" (the measured base moved by the
  /// commanded velocity along the commanded heading until that touchdown: the robot catches up
  /// when it lags) or "gait" (where the gait has it relative to the stance foot of the predicted
  /// footstep chain).
  std::string goal = "command";
  double w_base = 1.0;       ///< the base height and quaternion
  double w_joints = 0.1;     ///< the joint angles
  double w_velocity = 0.01;  ///< v⁻, v⁺
  double w_impulse = 1e-4;
  double min_step_width = 0.1, max_step_width = 0.6;
  /// > 0: the guards of the touchdowns after the first elastic, each landing point's violation
  /// costed this · |s| (HybridPlannerProblem's later_guard_slacks); 0: every guard hard. The
  /// first touchdown, the footstep the robot takes, is always hard.
  double guard_slack_weight = 0.0;
  std::string solver = "ipopt";
  /// default_solver_options(solver), with the JSON's `solver_options` keys over them.
  nlohmann::json solver_options = default_solver_options("ipopt");
  /// The authors' planner tolerance 1e-2 (FACTS.md), the constraints to 1e-4 (as the CoM
  /// planner's), at most 100 iterations; for Ipopt also MUMPS without its MC64 permutation and
  /// scaling (mumps_permuting_scaling 0, mumps_scaling 0): Ipopt redoes MUMPS's analysis at
  /// every solve, and MC64 was the largest part of it on these small, well-scaled systems.
  static nlohmann::json default_solver_options(const std::string& solver);
  /// A solve stopped by its iteration limit (or by the solver's time limit, e.g. Ipopt's
  /// `time_limit` in solver_options: a real-time budget) whose last iterate satisfies every constraint and
  /// bound to this (the dynamics, the hybrid constraints, the kinematics) is used as the plan: a
  /// feasible, not yet optimal plan, as a real-time iteration scheme would use it (0: never).
  double accept_violation = 1e-3;
  /// Which point such a solve yields: "last" (its last iterate, used when it satisfies
  /// accept_violation) or "best" (the last iterate if it does, else the point of lowest cost among
  /// all those the solver evaluated that do: optim::BestFeasiblePoint).
  std::string accept_point = "last";
  /// Where each planned footstep lands: "stance" (on the plane of the ground under the stance
  /// foot, all of them) or "terrain" (on the input's terrain under the predicted footstep: its
  /// tangent plane there is that touchdown's guard; the plane under the stance foot otherwise).
  std::string footstep_ground = "stance";
  bool warm_start = true;
  /// What a warm-started solve that fails is followed by: "none" (the failure stands) or "cold"
  /// (one more solve from the cold start, the gait's regularization targets with the measured
  /// first knot; its result, success or failure, is the plan's). A warm start carries the last
  /// plan's active set and duals across a jolt in the measured state, and the iterations from it
  /// can cycle where the gait's own point is feasible. With solver_options `time_limit` both
  /// solves share it: the retry gets the time the first left, and none when it used it all.
  std::string retry = "none";
  /// HybridPlannerParameters::first_velocity_weight (0: the measured ROM velocity fixed).
  double first_velocity_weight = 0.0;
  /// What predicts the ROM's lateral coordinate y₂: "rom" (its own row of g) or "lip" (g·y₂/y₃,
  /// RomPlanner::with_lip_lateral_dynamics): the OSC does not track y₂, so it follows the robot's
  /// pendulum-like lateral motion rather than a trained row (rom_planner.h, lateral_dynamics).
  std::string lateral_dynamics = "rom";
  /// "cost" (the cost's exact 2W only, the constraints' curvature left out: a constant Hessian,
  /// few cheap iterations from a warm start) or "quasi_newton" (the solver's, e.g. Ipopt's
  /// L-BFGS: about 8 times slower per plan in closed loop, docs/control.md).
  std::string hessian = "cost";
  /// With hessian "cost": δ added to the Hessian's diagonal (HybridPlannerProblem::set_cost_hessian).
  double hessian_damping = 0.0;
  static HybridPlannerOptions from_json(const nlohmann::json& j, const std::string& where = "hybrid_planner");
};

struct HybridPlannerInput {
  Eigen::VectorXd q, v;               ///< the measured full state (world)
  control::Side stance = control::Side::kLeft;
  double time_in_stride = 0.0;
  double stance_heading = 0.0;        ///< world yaw of the stance foot's frame
  double forward_velocity = 0.0;      ///< along the heading [m/s]
  double turning_rate = 0.0;          ///< [rad/s]
  double pelvis_height = std::numeric_limits<double>::quiet_NaN();  ///< the library's lookup (NaN: its middle)
  Eigen::Vector3d ground_normal = Eigen::Vector3d::UnitZ();  ///< the ground plane n·p = d (world)
  double ground_offset = 0.0;
  /// The ground's height and unit normal at (x, y) (world); used with options' footstep_ground
  /// "terrain" (empty: the ground plane above everywhere).
  std::function<void(double x, double y, double& height, Eigen::Vector3d& normal)> terrain;
  /// The parameters' post_impact_velocity_change (n_y, ROM coordinates; empty: none).
  Eigen::VectorXd post_impact_velocity_change;
};

struct HybridPlan {
  bool valid = false;
  HybridPlannerParameters parameters;  ///< what was solved (frames, targets)
  std::vector<Eigen::MatrixXd> z;      ///< n_s: 2 n_y × K knots, ROM coordinates of each stride
  std::vector<Eigen::VectorXd> q, v_minus, v_plus;  ///< n_s touchdown states (world)
  std::vector<Eigen::Vector3d> footsteps;           ///< n_s: the landing foot's centre at each touchdown
  Eigen::VectorXd x, lambda_g, lambda_x;            ///< the NLP solution (warm starts)
  control::Side stance = control::Side::kLeft;      ///< stride 0's side when planned
  double time = 0.0;                                ///< time_in_stride when planned
  control::Gait gait;                               ///< the library's gait at the commanded task
  bool converged = true;                            ///< false: accepted at the iteration limit (feasible)
  bool retried = false;                             ///< true: the warm start failed, the cold start gave it
};

/// The plan as a control::RomPlan (the CoM planner's, which rom_mpc samples and steps by; a
/// 3-dimensional ROM only, InputError otherwise): stride j from t_begin (the current stride's
/// start is t_now − time_in_stride), its frame's origin as its stance foot (the planned landing
/// for j ≥ 1) and its yaw, the knots and midpoints, ÿ = g(z, τ) at the knots, and the footsteps
/// where the touchdown states put the landing foot.
control::RomPlan to_rom_plan(const HybridPlan& plan, const HybridPlannerProblem& problem, double t_now);

class HybridPlanner {
 public:
  /// Throws InputError when the library lacks the ROM output or touchdown states (rebuild it
  /// with the gait_library study), its duration or ROM dimension does not match, or the options
  /// are bad. `solver` null: the registry's options.solver.
  HybridPlanner(std::shared_ptr<const robot::Robot> robot, std::shared_ptr<const rom::Rom> rom,
                std::shared_ptr<const control::GaitLibrary> library, HybridPlannerOptions options = {},
                std::shared_ptr<optim::NlpSolver> solver = nullptr);

  /// Plans from `in` into `plan` (valid when the solver succeeded). Warm-starts from the previous
  /// successful plan when it exists (shifted by a stride when the stance changed).
  optim::NlpResult plan(const HybridPlannerInput& in, HybridPlan& plan);
  /// The parameters and the cold start (the regularization targets) for `in`.
  HybridPlannerParameters parameters(const HybridPlannerInput& in) const { return parameters(in, gait(in)); }
  /// The same with the gait already looked up.
  HybridPlannerParameters parameters(const HybridPlannerInput& in, const control::Gait& g) const;
  /// The library's gait at the task `in` commands.
  control::Gait gait(const HybridPlannerInput& in) const;
  Eigen::VectorXd cold_start(const HybridPlannerParameters& p) const;
  const HybridPlannerProblem& problem() const { return *problem_; }
  const HybridPlannerOptions& options() const { return opt_; }
  void reset() { last_ = HybridPlan{}; }

 private:
  /// One solve from `start`, with the iteration limit's acceptance (accept_violation, accept_point).
  optim::NlpResult solve_accepting(const optim::NlpStart& start, bool& converged) const;

  std::shared_ptr<const robot::Robot> robot_;
  std::shared_ptr<const rom::Rom> rom_;
  std::shared_ptr<const control::GaitLibrary> library_;
  HybridPlannerOptions opt_;
  std::shared_ptr<optim::NlpSolver> solver_;
  std::unique_ptr<HybridPlannerProblem> problem_;
  HybridPlan last_;
};

}  // namespace romopt::trajopt
