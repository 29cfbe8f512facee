#pragma once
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
}  // namespace romopt::study
