#pragma once
// The initial guess of a walking problem: an IK-based nominal stride. At each knot the stance
// foot holds its anchors, the loop closures hold, the swing foot follows a straight line from
// one stride behind to its landing spot with a sine bump (clearance + 3 cm), and the base moves
// from half a stride behind the stance foot to half a stride ahead at the task's pelvis height;
// velocities and accelerations by finite differences, the weight shared by the stance contacts.
#include <Eigen/Core>

#include "romopt/trajopt/walking_problem.h"

namespace romopt::trajopt {

struct NominalGaitReport {
  double max_constraint_violation = 0;  ///< of the IK's hard constraints, over the knots
  bool success = true;
};

/// The decision vector of `problem` for the nominal stride. Throws StudyError if the IK fails
/// to hold the stance foot and loop closures at some knot.
Eigen::VectorXd nominal_gait(const WalkingProblem& problem, NominalGaitReport* report = nullptr);

}  // namespace romopt::trajopt
