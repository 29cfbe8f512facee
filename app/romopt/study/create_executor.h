#pragma once
// The executor an experiment asks for: its `executor` section, or the default.
#include <memory>

#include "romopt/exec/executor.h"
#include "romopt/experiment/experiment.h"

namespace romopt::study {

/// The plugin used when an experiment has no `executor` section: `processes` with one worker
/// per core.
constexpr const char* kDefaultExecutor = "processes";

/// Creates the experiment's `executor` section (InputError naming its JSON pointer on an unknown
/// plugin or option), or the default executor when there is none.
std::shared_ptr<exec::Executor> create_executor(const experiment::Experiment& exp,
                                                plugin::Registry& registry = plugin::Registry::global());

}  // namespace romopt::study
