#pragma once
#include "romopt/study/study.h"
#include "romopt/trajopt/gait_library.h"

namespace romopt::study {
/// `gait_library`: a ROM's own optimal gaits, for the planner's regularization (docs/control.md,
/// "Regularization"). One stride of trajectory optimization with the ROM embedded (R3; R2 for
/// "lip") at every task of a tensor grid over stride length, turning rate, incline and pelvis
/// height, each started from the previous task's solution, the failed ones then again from their
/// solved grid neighbours (trajopt::build_gait_library). Writes gait_library.json (schema
/// romopt.gait_library/1), rom.json (the ROM carrying the library under metadata.gait_library:
/// what rom_mpc picks up by itself), result.json (per task: solved, cost, iterations, time) and
/// a plot of the gaits.
StudySpec gait_library_study();

}  // namespace romopt::study
