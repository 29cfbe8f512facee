#pragma once
// The operational-space controller (paper Eq. 17, §VII-B): one dense QP per control tick over
// (v̇, u, λ) that tracks a set of outputs on the full robot,
//
//   min  Σ_i ‖J_i v̇ + J̇_i v − ÿ_i,cmd‖²_{W_i} + ‖u‖²_{W_u} + W_ε ‖J_c v̇ + J̇_c v‖² + reg
//   s.t. M v̇ + h = B u + J_cᵀ λ_c + J_lᵀ λ_l                 (full dynamics, damping in h)
//        J_l v̇ + J̇_l v = 0                                  (loop closures, exact)
//        friction pyramid (μ) in the ground frame, 0 ≤ n·λ_c ≤ blend · f_max  (per contact point)
//        −u_max ≤ u ≤ u_max
//   ÿ_cmd = ÿ_d + K_p (y_d − y) + K_d (ẏ_d − ẏ)     (orientation: K_p log(R_d Rᵀ))
//
// The contact constraints are relaxed (paper: "relaxed contact constraints, relaxed by slack
// variables ε"): the slack ε = J_c v̇ + J̇_c v is substituted into its cost W_ε‖ε‖², so the QP
// has no ε variables. Force blending at stance changes: a foot's normal forces are bounded by
// blend · f_max (blend from 0 to 1 over the transition, set_contacts()). A component of an
// output whose weight is 0 is not tracked (Table II: the ROM's second element).
//
// Solved with a qp_solver plugin (active_set_qp by default), warm-started from the previous
// tick's active set. compute() never throws for a failed QP: it returns the status, and the
// input falls back to the previous tick's u (counted in OscStats).
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "romopt/control/controller.h"
#include "romopt/control/osc_output.h"
#include "romopt/multibody/constraints.h"
#include "romopt/multibody/data.h"
#include "romopt/optim/qp_solver.h"

namespace romopt::robot {
class Robot;
}

namespace romopt::control {

struct OscGains {
  Eigen::VectorXd W, Kp, Kd;  ///< per component of the output (size dim)
  static OscGains uniform(int dim, double w, double kp, double kd);
};

struct OscOptions {
  double friction = 0.8;          ///< μ of the pyramid
  double input_weight = 1e-4;     ///< W_u (times identity)
  double contact_slack_weight = 1e4;  ///< W_ε
  double vdot_regularization = 1e-6;
  double force_regularization = 1e-8;  ///< on λ (N⁻² scale)
  double max_normal_force = 3000;      ///< f_max per contact point, N
  Eigen::Vector3d ground_normal = Eigen::Vector3d::UnitZ();
};

/// What one compute() did.
struct OscTick {
  optim::QpStatus status = optim::QpStatus::kInvalidProblem;
  bool fallback = false;     ///< the QP failed: u is the previous tick's
  double qp_seconds = 0;     ///< QP solve
  double total_seconds = 0;  ///< kinematics + QP assembly + solve
  int qp_iterations = 0;
  Eigen::VectorXd vdot;      ///< nv
  Eigen::VectorXd lambda;    ///< contact forces (3 per active point, world) then loop forces
  std::vector<TrackingError> tracking;  ///< ‖error‖ of each active output, before this tick's input
  std::string message;
};

class OperationalSpaceController {
 public:
  OperationalSpaceController(std::shared_ptr<const robot::Robot> robot, const OscOptions& options,
                             std::shared_ptr<optim::QpSolver> qp);
  ~OperationalSpaceController();

  /// Adds a tracked output; returns its index. Targets start at zero with the output inactive.
  int add_output(std::unique_ptr<OscOutput> output, const OscGains& gains);
  int num_outputs() const { return static_cast<int>(outputs_.size()); }
  const OscOutput& output(int i) const { return *outputs_[i].output; }
  /// Desired value (orientation: quaternion x, y, z, w), rate and acceleration; activates it.
  void set_target(int i, const Eigen::VectorXd& y_d, const Eigen::VectorXd& ydot_d, const Eigen::VectorXd& yddot_d);
  void set_active(int i, bool active);
  void set_gains(int i, const OscGains& gains);
  /// Feet (RobotSpec::feet indices) in contact, each with its force blend in [0, 1] (empty: all 1),
  /// and the ground's normal for the friction cones: one per foot, or one per contact point (the
  /// feet's points in order: a foot across a change of slope), or none (OscOptions::ground_normal).
  void set_contacts(const std::vector<int>& feet, const std::vector<double>& blend = {},
                    const std::vector<Eigen::Vector3d>& normals = {});

  /// The input for the measured state (u: nu). Evaluates the outputs first (last_value()).
  const OscTick& compute(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u);
  /// The output values of the last compute().
  const OscOutputValue& last_value(int i) const { return outputs_[i].value; }
  long ticks() const { return ticks_; }
  long fallbacks() const { return fallbacks_; }

 private:
  struct Tracked {
    std::unique_ptr<OscOutput> output;
    std::string name;  ///< output->name(), once
    OscGains gains;
    Eigen::VectorXd y_d, ydot_d, yddot_d;
    bool active = false;
    OscOutputValue value;
  };
  void rebuild_contacts();

  std::shared_ptr<const robot::Robot> robot_;
  OscOptions options_;
  std::shared_ptr<optim::QpSolver> qp_;
  std::vector<Tracked> outputs_;
  std::vector<int> feet_;
  std::vector<double> blend_;
  std::vector<double> point_blend_;  ///< per contact point of the active feet
  std::vector<Eigen::Vector3d> point_normal_;  ///< per contact point: its foot's ground normal
  multibody::ConstraintSet contacts_, loops_;
  std::unique_ptr<multibody::ConstraintData<double>> cdata_, ldata_;
  multibody::Data<double> data_;
  optim::QpProblem problem_;
  optim::QpResult result_;
  optim::QpWarmStart warm_;
  bool warm_valid_ = false;
  Eigen::VectorXd u_prev_;
  OscTick tick_;
  long ticks_ = 0, fallbacks_ = 0;
};

}  // namespace romopt::control
