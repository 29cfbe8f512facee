// romopt run FILE [--out DIR] [--resume DIR] [--quiet]: runs an experiment's study (the run
// protocol is the application layer's, romopt/run/run.h).
#include "command.h"
#include "romopt/run/run.h"

namespace {

int run_run(int argc, char** argv) {
  romopt::cli::Args args(argc, argv, {"out", "resume"}, {"quiet"});
  romopt::run::RunRequest request;
  request.file = args.require(0, "FILE (an experiment JSON file)");
  request.out = args.value("out");
  request.resume = args.value("resume");
  request.quiet = args.flag("quiet");
  return romopt::run::run_experiment(request);
}

}  // namespace

ROMOPT_CLI_COMMAND("run", "run an experiment's study and write its result folder",
                   "usage: romopt run FILE [--out DIR] [--resume DIR] [--quiet]\n\n"
                   "Validates FILE, runs its study and writes the result folder DIR\n"
                   "(default results/<FILE stem>): result.json, tables, plots and a copy of the\n"
                   "experiment. The folder appears atomically when the study ends. --resume DIR\n"
                   "continues a checkpointed run (studies that checkpoint); DIR may be what a\n"
                   "killed run of --out R left, R.partial-XXXXXX or R.checkpoint: the result then\n"
                   "goes to R (unless --out) and, on success, DIR is removed. Exit 0 on success,\n"
                   "1 if the study failed, 2 on bad input.\n\n"
                   "With \"executor\": {\"plugin\": \"mpi\"} in FILE, `mpirun -n K romopt run FILE`\n"
                   "spreads the inner solves over K ranks; only rank 0 writes DIR and prints.\n",
                   run_run)
