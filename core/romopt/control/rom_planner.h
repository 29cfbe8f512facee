#pragma once
// The ROM MPC planner (paper §VII-A, Eq. 16): every control cycle, from the measured ROM state
// relative to the current stance foot, plan n_s strides of the ROM and the footsteps that reach
// the commanded velocity and heading, with the NLP of rom_planner_problem.h solved by an
// `nlp_solver` plugin (the dense `sqp` by default, `ipopt` selectable), warm-started from the previous plan shifted in time.
//
//   RomPlanner planner(rom, RomPlannerOptions{});        // throws InputError for a wrong ROM
//   WalkingFsm fsm(0.4);
//   PlannerInput in;  in.time = t;  auto s = fsm.state(t);
//   in.time_in_stride = s.time_in_stride;  in.stance = s.stance;
//   in.stance_foot = foot;  in.stance_heading = yaw;  in.z0 = (CoM − foot, CoM velocity) in the foot frame;
//   in.command = {0.5, 0.0, 0.0};
//   PlannerResult r = planner.plan(in);                  // never throws for bad commands/states
//   const RomPlan& plan = planner.plan();                 // the last successful plan
//   PlanSample d = plan.sample(t);                         // y_d, ẏ_d, ÿ_d in the stance-foot frame
//   Eigen::Vector3d next = plan.next_footstep();           // world
//
// The ROM must be 3-dimensional with the embedding "CoM relative to the stance foot" (the LIP,
// Table I Example 5): y = s[0:3] for the embedding input s whose first signal is
// com_rel_stance_foot (checked numerically: Θe φe(s) = s[0:3] at random s). It is a left-support
// ROM; right-support strides use its mirror image y → (x, −y, z) (rom_planner_problem.h).
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/control/gait_library.h"
#include "romopt/control/rom_planner_problem.h"
#include "romopt/control/walking_fsm.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/rom/rom.h"

namespace romopt::control {

struct RomPlannerOptions {
  int n_strides = 2;            ///< n_s
  int knots_per_stride = 4;     ///< K (both ends included)
  double stride_duration = 0.4; ///< T [s] (the paper's hardware runs)
  /// The first stride lasts the remaining time of the current one, but at least this [s].
  double min_first_stride = 0.005;
  // Kinematic limits (box bounds; lateral values in the left-support convention).
  Eigen::Vector3d com_min{-0.4, -0.5, 0.5};  ///< CoM − stance foot, lower bounds [m]
  Eigen::Vector3d com_max{0.4, 0.5, 1.3};    ///< upper bounds [m]
  double max_step_x = 0.6;       ///< |τ_x|: forward/backward step length [m]
  double min_step_width = 0.1;   ///< lateral foot distance: the legs never cross [m]
  double max_step_width = 0.6;
  double max_speed = 3.0;        ///< |ẏ_i| bound at the free knots [m/s]
  // Cost weights.
  double w_vx = 0.1, w_vy = 0.1, w_vz = 1.0;  ///< ‖ẏ − v_d‖² per knot
  double w_height = 10.0;                     ///< (y_z − h_d)² per knot
  double w_step = 0.01;                       ///< ‖τ_fp‖²
  double w_goal = 10.0;  ///< ‖CoM displacement over the horizon − commanded one‖²
  double w_terminal = 1.0;  ///< ‖final CoM − foot (x, y) − the periodic gait's‖²
  // Command limits (beyond them a command is clamped, with a warning in PlannerResult).
  double max_forward_speed = 1.5, max_lateral_speed = 0.5, max_turning_rate = 1.5;
  double min_height = 0.5, max_height = 1.2;
  /// Turning rate used to reach a commanded heading: (ψ_d − ψ) / heading_time_constant, clamped.
  double heading_time_constant = 0.8;
  // Solver.
  /// The nlp_solver plugin: the dense SQP (plugins/solvers/sqp; 3-4x faster per warm plan than
  /// Ipopt + MUMPS here, docs/results.md) or "ipopt" (the options below are valid for both).
  std::string solver = "sqp";
  /// Options of the solver plugin; the defaults: the authors' tolerance 1e-2 (FACTS.md), the
  /// dynamics rows to 1e-4 (Ipopt's default constr_viol_tol).
  nlohmann::json solver_options = {{"tol", 1e-2}, {"constr_viol_tol", 1e-4}, {"print_level", 0}, {"max_iter", 100}};
  bool exact_hessian = true;  ///< false: the solver's quasi-Newton (Ipopt: L-BFGS, sqp: damped BFGS)
  /// With exact_hessian: the Hessian by forward differences of the exact Jacobian instead of the
  /// basis' exact second derivatives (cheaper for large bases; see docs/notes/2026-12-closed-loop.md).
  bool fd_hessian = true;
  bool warm_start = true;     ///< primal + dual from the previous plan shifted in time
  /// What predicts the lateral output y₂ (the CoM's lateral offset from the stance foot): "rom",
  /// the ROM's own row of g, or "lip", the LIP's g·y₂/y₃. The OSC does not track y₂ (paper
  /// §VIII-B: it competes with the pelvis roll), so y₂ follows the robot's own, pendulum-like
  /// lateral dynamics rather than a trained row, and a planner that predicts it with the trained
  /// row places the feet for a motion that does not happen (docs/notes/2026-12-evaluation.md, "Closed loop with
  /// a trained ROM"). Identical for the LIP itself.
  std::string lateral_dynamics = "rom";
  /// What the knots and footsteps are regularized toward: "command" (the commanded velocity and
  /// height at every knot, ‖τ‖², the periodic LIP gait at the end), "gait" (the ROM's own optimal
  /// gait interpolated at the commanded task from the gait library given to the planner:
  /// z − z_gait at every knot with w_gait_y / w_gait_ydot, ‖τ − τ_gait‖² with w_step, and the
  /// gait's post-touchdown CoM as the terminal target; the goal term stays), or "auto" (the gait
  /// when the planner has a library, else the command). docs/control.md, "Regularization".
  std::string regularization = "auto";
  Eigen::Vector3d w_gait_y{1.0, 0.0, 10.0};     ///< on y − y_gait per knot (x, y, z)
  Eigen::Vector3d w_gait_ydot{0.1, 0.0, 1.0};   ///< on ẏ − ẏ_gait per knot
  double w_gait_step = 1.0;                      ///< ‖τ − τ_gait‖² (replaces w_step)

  /// Reads the keys above (snake_case, vectors as 3-arrays) from a JSON object; unknown keys and
  /// wrong types throw InputError naming `where` and the key.
  static RomPlannerOptions from_json(const nlohmann::json& j, const std::string& where = "rom_planner");
};

/// What the planner is asked to do. NaN fields: see each. (The controller's WalkingCommand,
/// walking_command.h, maps to it: forward_velocity → vx, lateral_velocity → vy, turning_rate;
/// a pelvis height must be turned into a CoM height by the caller.)
struct PlannerCommand {
  double vx = 0.0;  ///< forward velocity along the heading [m/s] (NaN: 0)
  double vy = 0.0;  ///< lateral velocity, + left [m/s] (NaN: 0)
  double turning_rate = 0.0;  ///< [rad/s] (NaN: 0); ignored when `heading` is finite
  double heading = std::numeric_limits<double>::quiet_NaN();  ///< desired world yaw (NaN: none)
  double com_height = std::numeric_limits<double>::quiet_NaN();  ///< desired CoM height (NaN: keep measured)
  /// The pelvis height the gait library is looked up at (NaN: its axis' middle).
  double pelvis_height = std::numeric_limits<double>::quiet_NaN();
};

struct PlannerInput {
  double time = 0.0;            ///< absolute time of the measurement [s]
  double time_in_stride = 0.0;  ///< time already spent in the current stride (WalkingFsm)
  Side stance = Side::kLeft;
  Eigen::Vector3d stance_foot = Eigen::Vector3d::Zero();  ///< world position of the stance foot
  double stance_heading = 0.0;  ///< world yaw of the stance foot's frame
  /// (y, ẏ): CoM − stance foot and the CoM velocity, in the stance foot's frame (x along the
  /// heading, y left, z up), physical coordinates (the planner mirrors right support itself).
  Eigen::VectorXd z0 = Eigen::VectorXd::Zero(6);
  PlannerCommand command;
  /// The ground's height gradient (∂z/∂x, ∂z/∂y) in world axes, one plane under the whole
  /// horizon (zero: flat). On an incline the planned footsteps land on it: the touchdown lowers
  /// the CoM's height above the new stance foot by the step's rise. Non-finite: refused.
  Eigen::Vector2d ground_gradient = Eigen::Vector2d::Zero();
  /// The CoM velocity change at every planned touchdown, in ROM coordinates of the stride that
  /// begins there (left-support convention, so one value serves both sides): what the impact
  /// takes, which Eq. 15 sets to zero. rom_mpc estimates it from the touchdowns it sees
  /// (`impact_adaptation`). Non-finite: refused.
  Eigen::Vector3d touchdown_velocity_change = Eigen::Vector3d::Zero();
};

/// Desired ROM output at one time.
struct PlanSample {
  Eigen::Vector3d y = Eigen::Vector3d::Zero(), ydot = Eigen::Vector3d::Zero(), yddot = Eigen::Vector3d::Zero();
  int stride = 0;  ///< which planned stride
};

/// A plan: the ROM trajectory per stride at its knots, the footsteps and the timing.
struct RomPlan {
  struct Stride {
    Side stance = Side::kLeft;
    double t_begin = 0.0, t_end = 0.0;  ///< absolute times
    Eigen::Vector3d foot = Eigen::Vector3d::Zero();  ///< its stance foot, world
    double heading = 0.0;               ///< its frame's world yaw
    std::vector<double> t;              ///< K knot times (absolute)
    Eigen::MatrixXd z;                  ///< 6 × K, ROM coordinates (left-support convention)
    Eigen::MatrixXd zc;                 ///< 6 × (K−1) collocation midpoints, ROM coordinates
    Eigen::MatrixXd ydd;                ///< 3 × K: g(z) at the knots, ROM coordinates
    Eigen::Vector2d step = Eigen::Vector2d::Zero();  ///< τ_fp, ROM coordinates
  };
  bool valid = false;
  std::vector<Stride> strides;
  Eigen::Vector3d final_foot = Eigen::Vector3d::Zero();  ///< the footstep after the last stride
  double final_heading = 0.0;
  Eigen::VectorXd z_final;  ///< state after the last touchdown (ROM coordinates of its side)
  Eigen::VectorXd x;        ///< the NLP solution (for warm starts)
  Eigen::VectorXd lambda_g, lambda_x;

  /// y_d, ẏ_d, ÿ_d at absolute time t, physical coordinates in the frame of the stride's stance
  /// foot: y_d is the cubic Hermite interpolant of (y, ẏ) between knots, ẏ_d that of (ẏ, ÿ) and
  /// ÿ_d its derivative (the Hermite–Simpson interpolants, so ÿ_d = g(z) at the knots). Times
  /// outside the plan are clamped to it. Asserts valid.
  PlanSample sample(double t) const;
  /// The same in ROM coordinates.
  PlanSample sample_rom(double t) const;
  /// Where the current swing foot lands (world) and when.
  Eigen::Vector3d next_footstep() const { return strides.size() > 1 ? strides[1].foot : final_foot; }
  double touchdown_time() const { return strides.front().t_end; }
  /// Every planned footstep (world), n_s of them.
  std::vector<Eigen::Vector3d> footsteps() const;
  /// Every footstep's heading, n_s of them.
  std::vector<double> footstep_headings() const;
};

enum class PlanStatus {
  kSolved,       ///< a new plan
  kSolverFailed, ///< the solver did not converge; the previous plan is kept
  kBadInput,     ///< non-finite state or stance data; the previous plan is kept
};
const char* to_string(PlanStatus s);

struct PlannerResult {
  PlanStatus status = PlanStatus::kBadInput;
  std::string message;
  std::vector<std::string> warnings;  ///< clamped commands
  optim::NlpStatus nlp_status = optim::NlpStatus::kFailed;
  int iterations = 0;
  double solve_seconds = 0.0;  ///< wall time of the solver call
  double total_seconds = 0.0;  ///< wall time of plan()
  bool warm = false;           ///< warm-started
  bool ok() const { return status == PlanStatus::kSolved; }
};

class RomPlanner {
 public:
  /// `solver`: null = Registry::global().create<NlpSolver>(options.solver, options.solver_options).
  /// Throws InputError for a ROM whose embedding is not the CoM relative to the stance foot, or
  /// bad options.
  RomPlanner(const rom::Rom& rom, RomPlannerOptions options = {}, std::shared_ptr<optim::NlpSolver> solver = nullptr);

  /// Plans from `in`. On success the new plan replaces plan(); otherwise plan() stays the previous
  /// one (the caller keeps tracking it) and failures() counts up. Never throws for bad commands
  /// or states (they are clamped or refused with a message in the result).
  PlannerResult plan(const PlannerInput& in);
  const RomPlan& plan() const { return plan_; }
  bool has_plan() const { return plan_.valid; }
  int failures() const { return failures_; }
  int solves() const { return solves_; }
  /// Forgets the previous plan (the next solve starts cold).
  void reset() { plan_ = RomPlan{}; }
  /// The ROM's own optimal gaits to regularize toward (regularization "gait" or "auto"); null:
  /// none. Throws InputError when its duration differs from stride_duration by more than 1 %.
  void set_gait_library(std::shared_ptr<const GaitLibrary> library);
  const GaitLibrary* gait_library() const { return gaits_.get(); }
  /// Whether this planner regularizes toward the gait library.
  bool uses_gaits() const { return gaits_ && opt_.regularization != "command"; }

  const RomPlannerOptions& options() const { return opt_; }
  const RomPlannerProblem& problem() const { return *problem_; }
  const rom::Rom& rom() const { return *rom_; }

  /// Throws InputError unless the embedding of `rom` is the CoM relative to the stance foot.
  static void check_rom(const rom::Rom& rom);
  /// `rom` with its lateral row of g replaced by the LIP's g·y₂/y₃: the dynamics basis becomes
  /// composite(its basis, lip_dynamics), Θd gets two zero columns and row 1 picks g·y₂/y₃.
  static rom::Rom with_lip_lateral_dynamics(const rom::Rom& rom);

 private:
  RomPlannerParameters parameters(const PlannerInput& in, const PlannerCommand& cmd) const;
  PlannerCommand sanitize(const PlannerCommand& c, double measured_height, double heading,
                          std::vector<std::string>& warnings) const;
  Eigen::VectorXd cold_start(const RomPlannerParameters& p) const;
  bool shifted_start(const RomPlannerParameters& p, const PlannerInput& in, optim::NlpStart& start) const;
  RomPlan extract(const RomPlannerParameters& p, const PlannerInput& in, const optim::NlpResult& r) const;

  std::shared_ptr<const rom::Rom> rom_;
  RomPlannerOptions opt_;
  std::shared_ptr<optim::NlpSolver> solver_;
  std::unique_ptr<RomPlannerProblem> problem_;
  void gait_targets(RomPlannerParameters& p, const PlannerCommand& cmd) const;

  std::shared_ptr<const GaitLibrary> gaits_;
  RomPlan plan_;
  int failures_ = 0, solves_ = 0;
};

}  // namespace romopt::control
