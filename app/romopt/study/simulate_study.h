#pragma once
#include <vector>

#include "romopt/study/study.h"

namespace romopt::study {

/// `simulate`: a controller plugin drives the robot in a simulator plugin through a command
/// profile; trajectory, solve times, tracking, falls, footsteps and the periodic gait's torque
/// cost (docs/control.md).
StudySpec simulate_study();

/// The simulate study's check of each of `runs` (the sub-runs of a study that runs many), as
/// thorough as simulate_study().check on each, creating the plugins of equal sections once.
void check_simulate_runs(const std::vector<experiment::Experiment>& runs);

}  // namespace romopt::study
