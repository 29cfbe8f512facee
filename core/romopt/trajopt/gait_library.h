#pragma once
// A ROM's gait library (control::GaitLibrary) solved by trajectory optimization: one stride with
// the ROM embedded at every task of a grid. It needs nothing of an experiment, so it lives here
// rather than with the studies that run it (gait_library, model_optimization): the library's own
// tests of the planner build their gait library with it.
#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "romopt/control/gait_library.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/trajopt/task.h"
#include "romopt/trajopt/walking_options.h"
#include "romopt/trajopt/walking_problem.h"

namespace romopt::trajopt {

/// The gait of a solved stride: the CoM relative to the stance foot's centre in the stance
/// foot's heading frame (its line's yaw at the first knot), its velocity and acceleration at
/// every knot, and the swing foot's landing relative to the stance foot in that frame; mirrored
/// into left support when the stance foot is a right foot (its name contains "right").
control::Gait walking_gait(const WalkingProblem& problem, const Eigen::VectorXd& x);

/// A gait library's task grid: the axes and the task that fixes the other parameters.
struct GaitGrid {
  std::vector<control::GaitLibrary::Axis> axes;
  Task base;
  /// Every task, row-major over the axes (the last fastest).
  std::vector<Task> tasks() const;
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
                                                       const WalkingOptions& options,
                                                       optim::NlpSolver& solver, const GaitGrid& grid, bool quiet,
                                                       nlohmann::json& solves);
}  // namespace romopt::trajopt
