// romopt validate FILE: checks an experiment without running it.
#include <iostream>

#include "command.h"
#include "romopt/experiment/experiment.h"
#include "romopt/study/study.h"

namespace {
int run_validate(int argc, char** argv) {
  romopt::cli::Args args(argc, argv, {}, {"quiet"});
  const std::string& file = args.require(0, "FILE (an experiment JSON file)");
  auto exp = romopt::study::load_experiment(file);
  romopt::study::check_experiment(exp);  // what `romopt run` checks before it starts
  if (!args.flag("quiet")) {
    std::cout << file << ": valid (study " << exp.study;
    for (const auto& [key, ref] : exp.sections) std::cout << ", " << key << " = " << ref.plugin;
    std::cout << ")\n";
  }
  return 0;
}
}  // namespace

ROMOPT_CLI_COMMAND("validate", "check an experiment file without running it",
                   "usage: romopt validate FILE [--quiet]\n\n"
                   "Parses FILE, checks its study, plugin sections, options and settings (their\n"
                   "values, task ranges and the files they name, by the checks `romopt run`\n"
                   "makes before it starts), and reports the problems with their JSON pointer.\n"
                   "Exit 0 if valid, 2 if not.\n",
                   run_validate)
