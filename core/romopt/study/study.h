#pragma once
// Studies: what `romopt run` does with an experiment. A study is a function from a validated
// experiment to a result directory. Each declares the plugin sections it takes and its settings,
// so experiments are validated before anything runs.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "romopt/experiment/experiment.h"
#include "romopt/io/result_dir.h"
#include "romopt/plugin/options.h"

namespace romopt::exec {
class Executor;
}

namespace romopt::study {

struct SectionSpec {
  std::string key;    ///< the experiment's top-level key, e.g. "solver"
  std::string kind;   ///< the plugin kind, e.g. "nlp_solver"
  bool required = true;
  std::string help;
};

/// What a running study may use besides the experiment.
struct RunContext {
  bool quiet = false;       ///< no progress output
  std::string resume_dir;   ///< `--resume DIR`, for studies that checkpoint
  /// For studies with an `executor` section: the executor the CLI created (before any output,
  /// so that MPI is initialized and the non-root ranks stay silent). Empty: the study creates it.
  std::shared_ptr<exec::Executor> executor;
};

struct StudySpec {
  std::string name;
  std::string description;
  std::vector<SectionSpec> sections;
  plugin::OptionSpecs settings;
  /// Writes into `out` (which the CLI commits afterwards) and returns the exit code: 0, or
  /// kExitStudyFailed when part of the work failed but its results are written (e.g. an
  /// infeasible task among several). Throws StudyError when the study fails on valid input with
  /// nothing worth keeping, InputError on input problems found only while running.
  std::function<int(const experiment::Experiment&, io::ResultDir& out, const RunContext&)> run;
};

/// Every study the toolkit has, in a fixed order.
const std::vector<StudySpec>& studies();
/// nullptr if unknown.
const StudySpec* find_study(const std::string& name);

}  // namespace romopt::study
