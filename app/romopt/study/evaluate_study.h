#pragma once
#include "romopt/study/study.h"

namespace romopt::study {

/// `evaluate`: cost landscapes of ROMs over a two-dimensional task grid (paper §VIII, Fig. 7).
/// C1 ("trajopt"): the cost of the full-model trajectory optimization constrained to each ROM;
/// C2 ("closed_loop"): the torque cost of the periodic gait of a `simulate` run with the ROM's
/// MPC. Ratios R3/R2, tasks gained and lost, the largest reduction (docs/evaluation.md).
StudySpec evaluate_study();

}  // namespace romopt::study
