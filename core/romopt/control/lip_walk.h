#pragma once
// The LIP itself walking under a RomPlanner (no full robot): re-plan every `dt`, the plan's
// footstep becomes the stance foot at each of the FSM's touchdowns, and the LIP is integrated
// exactly (constant height above the foot) between re-plans. The planner's own "does it walk"
// check (tests/core/control) and the load of its benchmark (bench/control/bench_rom_planner).
#include <Eigen/Core>
#include <vector>

#include "romopt/control/rom_planner.h"

namespace romopt::control {

struct LipWalkStart {
  Eigen::Vector3d foot = Eigen::Vector3d(0.0, 0.1, 0.0);  ///< the first (left) stance foot, world
  Eigen::Vector3d com = Eigen::Vector3d(0.0, 0.1, 0.9);   ///< the CoM, at rest
};

/// One re-plan and the step after it.
struct LipWalkStep {
  double t = 0.0;            ///< time of the re-plan
  PlannerResult result;      ///< what plan() returned
  double cpu_seconds = 0.0;  ///< the calling thread's CPU time in plan()
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< the CoM at t + dt
  double heading = 0.0;      ///< the stance foot's heading during the step
};

std::vector<LipWalkStep> walk_lip(RomPlanner& planner, const PlannerCommand& command, double duration, double dt,
                                  const LipWalkStart& start = {});

/// The same closed loop with the planner's own ROM as the plant instead of the LIP: between
/// re-plans the CoM relative to the stance foot, in the foot's frame, follows ÿ = g(y, ẏ) of
/// planner.rom() (left-support coordinates; during right support mirrored, y → (x, −y, z), as the
/// planner does), integrated by RK4 with `substeps` steps per tick. For the LIP ROM it is walk_lip
/// up to the integration error. For timing the planner along states its own ROM produces.
std::vector<LipWalkStep> walk_rom(RomPlanner& planner, const PlannerCommand& command, double duration, double dt,
                                  const LipWalkStart& start = {}, int substeps = 10);

}  // namespace romopt::control
