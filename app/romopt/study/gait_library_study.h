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
/// height, each started from the previous task's solution, the failed ones then again from their
/// solved grid neighbours (build_gait_library). Writes gait_library.json (schema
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

/// The grid neighbours of flat index i (row-major over axes of sizes `dims`, the last fastest):
/// one step down then up along each axis in turn, where the axis has them.
std::vector<size_t> grid_neighbours(const std::vector<size_t>& dims, size_t i);

/// Solves one stride with `rom` embedded at every task of `grid`, each started from the previous
/// task's solution (retried from the nominal gait when that fails), with progress unless quiet.
/// Then, while that solves any, every failed task again from each solved grid neighbour, nearest
/// first, and where that fails through the task halfway to it. `solves` gets one record per task
/// (task, solved, status, cost, iterations, seconds, start, attempts, violation, the ROM's output
/// rom_y). Returns the library, or nothing when a task is still not solved.
std::optional<control::GaitLibrary> build_gait_library(std::shared_ptr<const robot::Robot> robot,
                                                       std::shared_ptr<const rom::Rom> rom,
                                                       const trajopt::WalkingOptions& options,
                                                       optim::NlpSolver& solver, const GaitGrid& grid, bool quiet,
                                                       nlohmann::json& solves);
}  // namespace romopt::study
