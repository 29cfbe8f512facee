#pragma once
// Options of the walking trajectory optimization (WalkingProblem): transcription, cost weights
// and the task constraints the paper relies on. Defaults follow the authors' code (FACTS.md);
// see docs/trajopt.md.
#include <nlohmann/json.hpp>
#include <string>

#include "romopt/robot/robot.h"

namespace romopt::trajopt {

/// Cost (trapezoidal integral over the stride):
///   ∫ w_u‖u‖² + w_v‖v‖² + w_v̇‖v̇‖² + w_λ‖λ‖² + w_hip‖q_hip roll, yaw‖² dt  +  w_du Σ‖u_{k+1} − u_k‖²
/// The last three are the small regularization of the authors' code.
struct CostWeights {
  double u = 0.1, v = 1.0, vdot = 0.0;
  double lambda = 0.0, input_rate = 0.0, hip_roll_yaw = 0.0;
};

/// The swing foot constrained to the controller's cubic spline (paper §VIII-B,
/// control/swing_foot_spline.h): at every interior knot k the swing foot's reference point
/// p_sw(q_k) lies within ±tolerance (per world component) of the spline at t_k from p_sw(q_0) to
/// the landing spot with its apex `height` above their midpoint along the ground normal.
struct SwingSplineOptions {
  bool enabled = false;
  double height = 0.05;     ///< apex above the start–end midpoint (m); the authors' 0.05
  double tolerance = 0.0;   ///< ± per component (m); the authors' code: equality
};

struct WalkingOptions {
  int knots = 20;  ///< knots of the stride (the post-impact state comes on top)
  CostWeights weights;
  double friction = 0.8;  ///< μ of the linearized (pyramid) friction cone
  /// The swing foot's reference point is at least this high above the ground at the middle
  /// knot (m); < 0: no clearance constraint.
  double swing_clearance = 0.05;
  /// Line feet: each contact point carries at least this fraction of the foot's normal force
  /// (keeps the centre of pressure near the foot centre; 0.5 pins it there); < 0: off.
  double cop_margin = -1.0;
  /// Half-gait periodicity x₀ = mirror(x⁺), relaxed to ±tolerance (positions, velocities).
  double periodic_q_tolerance = 1e-3, periodic_v_tolerance = 1e-2;
  int stance_foot = 0;  ///< index into the spec's feet (the other foot swings)
  /// Off by default. When on, it replaces the middle-knot clearance (the spline sets the swing
  /// height; the swing foot still stays ≥ 0 above the ground at every interior knot).
  SwingSplineOptions swing_spline;
  /// Threads evaluating the constraint blocks, their Jacobians and the Hessian blocks inside one
  /// solve (the solver itself stays on the calling thread). Every count gives bit-identical
  /// numbers. 0: automatic (resolved_threads()); 1: no threads.
  int threads = 0;

  /// `threads`, or for 0: the environment variable ROMOPT_TRAJOPT_THREADS if set (> 0); 1 in a
  /// fork()ed child process (the `processes` executor's workers: they already fill the cores) and
  /// in an MPI launch with several ranks on the node; otherwise the CPUs this process may run on
  /// (sched_getaffinity), at most 8.
  int resolved_threads() const;

  /// The defaults for a robot: the authors' weights for Cassie (u 2e-4, v 0.1, v̇ 1e-5) or the
  /// five-link (u 0.1, v 1), and the robot spec's friction coefficient.
  static WalkingOptions defaults_for(const robot::Robot& robot);
  /// Overrides from JSON (keys: knots, weights{u,v,vdot,lambda,input_rate,hip_roll_yaw},
  /// friction, swing_clearance, cop_margin, periodic_q_tolerance, periodic_v_tolerance,
  /// stance_foot (a foot name), swing_spline ({"height": m, "tolerance": m}; true: the defaults;
  /// false/null: off), threads (>= 0)). InputError naming `where`.
  void apply_json(const nlohmann::json& j, const robot::Robot& robot, const std::string& where);
  nlohmann::json to_json() const;
};

}  // namespace romopt::trajopt
