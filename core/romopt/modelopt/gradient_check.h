#pragma once
// Checking the Envelope-Theorem gradient of a walking problem's optimal cost J*(θ) (the
// `romopt check-gradient` command; docs/modelopt.md "Gradient checks"). Along random unit
// directions d of θ, three directional derivatives at the solution for θ:
//   envelope  ∇θJ*·d with ∇θJ* = λᵀ∂g/∂θ (envelope_gradient.h)
//   fd        (J*(θ+εd) − J*(θ−εd)) / 2ε, each side re-solved warm-started from the solution at θ
//   ift       ∇f·dx + ∂f/∂θ·d with dx from the KKT system of the active set (ift_sensitivity.h);
//             its right-hand side: ∂g/∂θ·d exact (WalkingProblem::rom_parameter_jacobian),
//             ∂(∇ₓL)/∂θ·d = ∂(∇f + Jᵀλ)/∂θ·d by a central difference in θ (problems rebuilt
//             with θ ± theta_step·d, evaluated at x*).
// Also: dx against the re-solved (x*(θ+εd) − x*(θ−εd)) / 2ε, and the time each method took.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "romopt/modelopt/ift_sensitivity.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/rom/rom.h"
#include "romopt/robot/robot.h"
#include "romopt/trajopt/task.h"
#include "romopt/trajopt/walking_options.h"
#include "romopt/trajopt/walking_problem.h"

namespace romopt::modelopt {

/// What a walking problem is made of, but the ROM (which the checks perturb).
struct WalkingCase {
  std::shared_ptr<const robot::Robot> robot;
  trajopt::Task task;
  trajopt::WalkingOptions options;
  /// The problem with `rom` (θ as set in it).
  std::unique_ptr<trajopt::WalkingProblem> problem(const rom::Rom& rom) const;
};

/// The central difference of the re-solved optimal cost along d.
struct CostDifference {
  bool ok = false;      ///< both solves converged
  std::string message;  ///< which side failed, and the solver's status
  double derivative = std::numeric_limits<double>::quiet_NaN();
  double cost_plus = 0, cost_minus = 0;
  Eigen::VectorXd x_plus, x_minus;
  /// The solver's status of each side ("solved", or "acceptable": converged only to the
  /// solver's looser acceptable tolerance, which limits the difference's accuracy).
  std::string status_plus, status_minus;
  double seconds = 0;  ///< the two solves
};

/// (J*(θ+εd) − J*(θ−εd)) / 2ε with θ = rom.theta(), each side solved from `warm`.
CostDifference resolved_cost_difference(const WalkingCase& c, const rom::Rom& rom, optim::NlpSolver& solver,
                                        const optim::NlpStart& warm, const Eigen::VectorXd& d, double epsilon);

/// ∂(∇ₓL)/∂θ·d (n) and ∂g/∂θ·d (m) at (x, λ_g) of `p` (whose ROM is `rom`), and ∂f/∂θ·d: the
/// IFT's right-hand sides (above).
struct ThetaDerivatives {
  Eigen::VectorXd dgradL, dg;
  double df = 0;
};
ThetaDerivatives walking_theta_derivatives(const WalkingCase& c, const rom::Rom& rom, const trajopt::WalkingProblem& p,
                                           const Eigen::VectorXd& x, const Eigen::VectorXd& lambda_g,
                                           const Eigen::VectorXd& d, double theta_step);

struct GradientCheckOptions {
  int directions = 3;
  double epsilon = 1e-5;     ///< the finite difference's step in θ
  std::uint64_t seed = 7;    ///< of the directions (normal entries, normalized; mt19937_64)
  double theta_step = 1e-6;  ///< the IFT mixed term's step in θ
  bool ift = true;
  bool fd = true;  ///< false: skip the re-solves (envelope and IFT only)
  IftOptions ift_options;
};

struct DirectionCheck {
  Eigen::VectorXd d;
  double envelope = 0, fd = 0, ift = std::numeric_limits<double>::quiet_NaN();
  double fd_seconds = 0, ift_seconds = 0;  ///< per direction (the IFT's shared set-up is apart)
  bool fd_ok = false;
  std::string fd_message;
  std::string fd_status;  ///< "<status at θ+εd>/<status at θ−εd>", e.g. "solved/acceptable"
  double cost_plus = 0, cost_minus = 0;
  double ift_residual = std::numeric_limits<double>::quiet_NaN();  ///< the KKT solve's relative residual
  /// ‖dx − dx_fd‖ / ‖dx_fd‖, dx_fd = (x*(θ+εd) − x*(θ−εd)) / 2ε.
  double dx_relative_difference = std::numeric_limits<double>::quiet_NaN();
  double dx_norm = std::numeric_limits<double>::quiet_NaN(), dx_fd_norm = std::numeric_limits<double>::quiet_NaN();
  /// The largest |t| for which the IFT's linear path x* + t·dx keeps every inactive row and
  /// bound inside its bounds (linearized: g + t(J dx + ∂g/∂θ·d)): beyond it the active set
  /// changes, so a finite difference with ε above it measures another branch.
  double ift_step_limit = std::numeric_limits<double>::quiet_NaN();
};

struct GradientCheck {
  bool solved = false;  ///< the solve at θ converged
  std::string message;  ///< why not
  double cost = 0;
  int iterations = 0;
  double solve_seconds = 0;
  Eigen::VectorXd theta, gradient;
  double envelope_seconds = 0;  ///< the whole envelope gradient, once
  bool ift_ok = false;
  std::string ift_message;
  IftInfo ift;  ///< includes the shared Hessian and factorization times
  std::vector<DirectionCheck> directions;
  GradientCheckOptions options;
  /// The solve at θ, every finite-difference solve and (if asked) the IFT worked.
  bool ok() const;
  nlohmann::json to_json() const;
};

/// Solves the problem with `rom` from `start` (the nominal gait if empty), then the checks.
/// Throws InputError if the ROM has no trainable parameters.
GradientCheck check_gradient(const WalkingCase& c, const rom::Rom& rom, optim::NlpSolver& solver,
                             const GradientCheckOptions& options = {}, const optim::NlpStart* start = nullptr);

/// |a − ref| / |ref| (∞ when ref is 0 and a is not).
double relative_difference(double a, double ref);

}  // namespace romopt::modelopt
