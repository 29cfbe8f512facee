#pragma once
// `push_recovery`: how hard each listed ROM's walking robot can be pushed and keep walking. Each
// ROM walks the same simulate run once per impulse of a list, pushed once (the `push` setting: a
// direction, a duration, a time or a phase of the gait); a run survives when it does not fall.
// Per ROM the largest impulse survived with every smaller one survived too (docs/sims.md,
// "Pushes").
#include "romopt/study/study.h"

namespace romopt::study {

StudySpec push_recovery_study();

}  // namespace romopt::study
