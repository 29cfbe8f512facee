#pragma once
#include "romopt/study/study.h"

namespace romopt::study {
/// `trajopt`: one stride of walking per task by DIRCON trajectory optimization, for each ROM
/// setting (R1 "none": the full model; R2 "lip": the LIP embedded; R3: a ROM file), with
/// cost ratios against R1, constraint violation, re-integration drift and solver statistics.
/// Writes result.json (schema romopt.trajopt/1, docs/trajopt.md) and a plot per solve.
StudySpec trajopt_study();
}  // namespace romopt::study
