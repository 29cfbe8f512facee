#pragma once
// Starting a walking problem from a nearby task's solution. The solution is carried over whole
// (primal and dual), with each knot's configuration moved by how the nominal gait (IK) moves
// between the two tasks: the base position and the joint angles by b_k − a_k, a and b the nominal
// configurations of the old and the new task; the base orientation is kept (the move on the
// manifold, q ⊕ (b ⊖ a), made a turning-rate change fail). The move puts the swing foot near the new landing spot and the
// pelvis near the new height before the first iteration; unmoved, Ipopt spends its first
// iterations on short steps towards them (Cassie R2, stride +3 cm: 19 iterations unmoved, 13
// moved; +7 cm: 58 and 19; docs/trajopt.md, "Warm starts"). Velocities, accelerations, forces,
// inputs, the ROM's inputs and the multipliers are kept as they are.
//
//   const Eigen::VectorXd b = nominal_configurations(problem);       // one IK nominal gait
//   optim::NlpStart s = previous.start_for(problem, b);              // moved
//   ... solve ...;  pool.push_back(WarmStart::of(problem.task(), result, b));
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "romopt/optim/nlp_solver.h"
#include "romopt/trajopt/task.h"
#include "romopt/trajopt/walking_problem.h"

namespace romopt::trajopt {

/// The knots' configurations of a decision vector of `p`, stacked knot after knot (N·nq).
Eigen::VectorXd knot_configurations(const WalkingProblem& p, const Eigen::VectorXd& x);

/// `p`'s nominal gait, built on first use and kept: the cold start and, for the moves, its knot
/// configurations (one IK for both).
class NominalGait {
 public:
  explicit NominalGait(const WalkingProblem& p) : p_(p) {}
  /// nominal_gait(p); throws StudyError when its IK fails for the task.
  const Eigen::VectorXd& x();
  /// knot_configurations of x(); empty when the IK fails (a start is then not moved).
  const Eigen::VectorXd& configurations();

 private:
  const WalkingProblem& p_;
  bool built_ = false, failed_ = false;
  Eigen::VectorXd x_, q_;
  void build();
};

/// NominalGait(p).configurations().
Eigen::VectorXd nominal_configurations(const WalkingProblem& p);

/// A solved stride kept to start a nearby task from.
struct WarmStart {
  Task task;
  Eigen::VectorXd x, lambda_g, lambda_x;
  Eigen::VectorXd nominal_q;  ///< nominal_configurations for `task`; empty: unknown (not moved)

  static WarmStart of(const Task& task, const optim::NlpResult& r, const Eigen::VectorXd& nominal_q);
  /// {task, x, lambda_g, lambda_x, nominal_q} ("nominal_q" optional when reading).
  nlohmann::json to_json() const;
  static WarmStart from_json(const nlohmann::json& j, const std::string& where);

  /// Whether x fits `problem` (same number of variables).
  bool fits(const WalkingProblem& problem) const { return x.size() == problem.num_variables(); }
  /// The primal-dual start for `problem`, its knot configurations (base position and joints)
  /// moved by `nominal_to` (nominal_configurations(problem)) − nominal_q when both are given and
  /// fit; not moved otherwise. Throws InputError when the point does not fit `problem`.
  optim::NlpStart start_for(const WalkingProblem& problem, const Eigen::VectorXd& nominal_to = {}) const;
};

}  // namespace romopt::trajopt
