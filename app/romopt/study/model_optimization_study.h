#pragma once
#include "romopt/rom/rom.h"
#include "romopt/study/study.h"

namespace romopt::study {
/// `model_optimization`: Algorithm 1 of the paper. Each iteration samples N tasks from the task
/// distribution (seeded), solves each task's walking problem with the current ROM (warm-started
/// from the nearest task's solution of the previous iteration), normalizes its cost by the
/// task's full-model (R1) cost (solved once per task and cached), averages the Envelope-Theorem
/// gradients of the successful solves and steps (modelopt/step_rule.h). The LIP is iteration 0.
/// Checkpoints every iteration; `--resume DIR` continues. The N inner solves of an iteration are
/// one map() of the experiment's executor (processes by default, mpi, serial; docs/modelopt.md);
/// the result does not depend on the executor or the worker count.
StudySpec model_optimization_study();

/// The study's settings (what `settings` of a model_optimization experiment may hold), for
/// studies that run model optimizations themselves (compare_bases).
const plugin::OptionSpecs& model_optimization_settings();

/// The study's check (StudySpec::check) of `exp`, with `initial_rom` as in run_model_optimization.
void check_model_optimization(const experiment::Experiment& exp, const rom::Rom* initial_rom = nullptr);

/// The study's run: `exp` has the sections robot, solver (and optionally executor) and
/// model_optimization_settings() validated in `exp.settings`. `initial_rom`, if given, replaces
/// the LIP of `settings.lip` as iteration 0 (and is part of the resume fingerprint). Writes
/// result.json (romopt.model_optimization/1), iterations.csv, rom.json, checkpoint.json into
/// `out` and keeps the live checkpoint in `<out.out()>.checkpoint` until it ends;
/// `ctx.resume_dir` resumes, `ctx.executor` (if set) runs the inner solves.
int run_model_optimization(const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx,
                           const rom::Rom* initial_rom = nullptr);
}  // namespace romopt::study
