#pragma once
#include "romopt/study/study.h"

namespace romopt::study {
/// `compare_bases`: several basis configurations of the initial LIP ROM (monomial or
/// trigonometric extra features of given orders, "both" or only g trained) optimized by the same
/// model optimization (the `model_optimization` study's settings, same task distribution and
/// seed), one after the other, each into its own subfolder <name>/ holding that run's
/// model_optimization result; then a table (compare_bases.csv, result.json
/// romopt.compare_bases/1) and compare_bases.png of final normalized cost, iterations, time per
/// iteration, number of parameters and the ROM planner's solve time (median/p99 over a short
/// ROM-only closed-loop walk, control/lip_walk.h; ROMs of the CoM-relative-to-stance-foot class
/// only, "n/a" with the reason otherwise). Each configuration checkpoints; `--resume DIR`
/// continues each where it stopped. See docs/evaluation_bases.md.
StudySpec compare_bases_study();
}  // namespace romopt::study
