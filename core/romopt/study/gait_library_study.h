#pragma once
#include <Eigen/Core>

#include "romopt/control/gait_library.h"
#include "romopt/study/study.h"
#include "romopt/trajopt/walking_problem.h"

namespace romopt::study {
/// `gait_library`: a ROM's own optimal gaits, for the planner's regularization (docs/control.md,
/// "Regularization"). One stride of trajectory optimization with the ROM embedded (R3; R2 for
/// "lip") at every task of a tensor grid over stride length, turning rate, incline and pelvis
/// height, each started from its grid neighbour's solution. Writes gait_library.json (schema
/// romopt.gait_library/1), rom.json (the ROM carrying the library under metadata.gait_library:
/// what rom_mpc picks up by itself), result.json (per task: solved, cost, iterations, time) and
/// a plot of the gaits.
StudySpec gait_library_study();

/// The gait of a solved stride: the CoM relative to the stance foot's centre in the stance
/// foot's heading frame (its line's yaw at the first knot), its velocity and acceleration at
/// every knot, and the swing foot's landing relative to the stance foot in that frame; mirrored
/// into left support when the stance foot is a right foot (its name contains "right").
control::Gait walking_gait(const trajopt::WalkingProblem& problem, const Eigen::VectorXd& x);
}  // namespace romopt::study
