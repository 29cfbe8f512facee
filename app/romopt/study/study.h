#pragma once
// Studies: what `romopt run` does with an experiment. A study is a function from a validated
// experiment to a result directory. Each declares the plugin sections it takes, its settings and
// the check of their values, so experiments are validated before anything runs: `romopt validate`
// and `romopt run` both call check_experiment(), so they refuse the same bad input.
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

/// What a running study may use besides the experiment.
struct RunContext {
  bool quiet = false;       ///< no progress output
  std::string resume_dir;   ///< `--resume DIR`, for studies that checkpoint
  /// For studies with an `executor` section: the executor the CLI created (before any output,
  /// so that MPI is initialized and the non-root ranks stay silent). Empty: the study creates it.
  std::shared_ptr<exec::Executor> executor;
};

/// A study: its schema (name, plugin sections, settings: what parse_experiment checks), and what
/// it does.
struct StudySpec : experiment::StudySchema {
  std::string description;
  /// Reads and checks every setting's value (and what they refer to: ROM files, the robot's
  /// parts) as `run` reads them, by the same code, without solving or simulating anything;
  /// throws InputError naming the file and JSON pointer. `run` may assume it passed.
  std::function<void(const experiment::Experiment&)> check;
  /// Writes into `out` (which the CLI commits afterwards) and returns the exit code: 0, or
  /// kExitStudyFailed when part of the work failed but its results are written (e.g. an
  /// infeasible task among several). Throws StudyError when the study fails on valid input with
  /// nothing worth keeping, InputError on input problems found only while running.
  std::function<int(const experiment::Experiment&, io::ResultDir& out, const RunContext&)> run;
};

/// A run's label as a result sub-folder name: letters, digits, '-' and '_' kept, others '_'.
std::string folder_name(const std::string& label);

/// Every study the toolkit has, in a fixed order.
const std::vector<StudySpec>& studies();
/// nullptr if unknown.
const StudySpec* find_study(const std::string& name);

/// experiment::parse_experiment() and load_experiment() against the schemas of studies().
experiment::Experiment parse_experiment(const std::string& text, const std::string& file,
                                        plugin::Registry& registry = plugin::Registry::global());
experiment::Experiment load_experiment(const std::string& path,
                                       plugin::Registry& registry = plugin::Registry::global());

/// The front door of `romopt validate` and `romopt run`: the study's check of an experiment that
/// parse_experiment() accepted. Throws InputError; returns the study.
const StudySpec& check_experiment(const experiment::Experiment& exp);

/// What `romopt run` does with an experiment before its study starts: check_experiment(), then,
/// for a study with an executor section, the executor (under mpirun this initializes MPI, before
/// any output). Throws InputError on bad input.
struct RunStart {
  const StudySpec* spec = nullptr;
  std::shared_ptr<exec::Executor> executor;  ///< empty for a study without an executor section
};
RunStart start_run(const experiment::Experiment& exp);

}  // namespace romopt::study
