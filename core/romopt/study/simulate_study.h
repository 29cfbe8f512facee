#pragma once
#include "romopt/study/study.h"

namespace romopt::study {

/// `simulate`: a controller plugin drives the robot in a simulator plugin through a command
/// profile; trajectory, solve times, tracking, falls, footsteps and the periodic gait's torque
/// cost (docs/control.md).
StudySpec simulate_study();

}  // namespace romopt::study
