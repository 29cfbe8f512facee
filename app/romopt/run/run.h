#pragma once
// The run protocol of `romopt run`: an experiment file, checked before anything is written, runs
// its study into a result folder that appears atomically when the study ends (io::ResultDir),
// with a copy of the experiment and run.json; a run resumes from a finished result or from what a
// killed run left behind (its folder under assembly or its live checkpoint).
#include <optional>
#include <string>

namespace romopt::run {

/// What `romopt run FILE [--out DIR] [--resume DIR] [--quiet]` asks for.
struct RunRequest {
  std::string file;                   ///< the experiment file
  std::optional<std::string> out;     ///< --out DIR; default results/<FILE stem>
  std::optional<std::string> resume;  ///< --resume DIR
  bool quiet = false;                 ///< --quiet: no progress output
};

/// R for what a killed run of `--out R` leaves behind: its result folder under assembly
/// `R.partial-XXXXXX` (io::ResultDir) or its live checkpoint `R.checkpoint`; "" for any other
/// folder (a finished result is not a leftover).
std::string leftover_of(std::string dir);

/// Validates the experiment (the checks of `romopt validate`), runs its study into the result
/// folder and commits it, then removes a resumed leftover. Progress goes to stderr unless quiet;
/// the result folder's path to stdout. Returns the study's exit code (romopt::ExitCode); throws
/// InputError on bad input and StudyError when the study fails with nothing worth keeping.
int run_experiment(const RunRequest& request);

}  // namespace romopt::run
