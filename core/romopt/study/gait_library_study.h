#pragma once
#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "romopt/control/gait_library.h"
#include "romopt/study/study.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/trajopt/task.h"
#include "romopt/trajopt/walking_options.h"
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

/// A gait library's task grid: the axes and the task that fixes the other parameters.
struct GaitGrid {
  std::vector<control::GaitLibrary::Axis> axes;
  trajopt::Task base;
  /// Every task, row-major over the axes (the last fastest).
  std::vector<trajopt::Task> tasks() const;
};
/// Reads `grid` ({"stride_length": [...], ...}: each axis strictly increasing) and `task`;
/// InputError naming `where` + "/grid" or "/task".
GaitGrid read_gait_grid(const nlohmann::json& grid, const nlohmann::json& task, const std::string& where);

/// Solves one stride with `rom` embedded at every task of `grid`, each started from the previous
/// task's solution (retried from the nominal gait when that fails), with progress unless quiet.
/// `solves` gets one record per task (task, solved, status, cost, iterations, seconds, start,
/// violation, the ROM's output rom_y). Returns the library, or nothing when a task failed.
std::optional<control::GaitLibrary> build_gait_library(std::shared_ptr<const robot::Robot> robot,
                                                       std::shared_ptr<const rom::Rom> rom,
                                                       const trajopt::WalkingOptions& options,
                                                       optim::NlpSolver& solver, const GaitGrid& grid, bool quiet,
                                                       nlohmann::json& solves);
}  // namespace romopt::study
