// romopt run FILE [--out DIR] [--resume DIR] [--quiet]: runs an experiment's study.
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <unistd.h>

#include "command.h"
#include "romopt/common/error.h"
#include "romopt/exec/create_executor.h"
#include "romopt/exec/executor.h"
#include "romopt/experiment/experiment.h"
#include "romopt/io/json_file.h"
#include "romopt/study/study.h"

namespace {

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

int run_run(int argc, char** argv) {
  romopt::cli::Args args(argc, argv, {"out", "resume"}, {"quiet"});
  const std::string& file = args.require(0, "FILE (an experiment JSON file)");
  const std::string text = romopt::io::read_text_file(file);
  auto exp = romopt::experiment::parse_experiment(text, file);
  const auto* spec = romopt::study::find_study(exp.study);
  std::string out = args.value("out").value_or("");
  if (out.empty()) out = args.value("resume").value_or("");
  if (out.empty()) out = "results/" + std::filesystem::path(file).stem().string();

  romopt::study::RunContext ctx;
  ctx.quiet = args.flag("quiet");
  ctx.resume_dir = args.value("resume").value_or("");
  // A finished run's folder, or the live checkpoint folder a killed run leaves beside it.
  if (!ctx.resume_dir.empty() && !std::filesystem::is_directory(ctx.resume_dir) &&
      !std::filesystem::is_directory(ctx.resume_dir + ".checkpoint"))
    throw romopt::InputError("--resume " + ctx.resume_dir, "no such result folder (nor " + ctx.resume_dir +
                                                               ".checkpoint) to resume from");

  // A study with an executor gets it from here, before any output: under mpirun this initializes
  // MPI, and the ranks other than 0 run the study silently into a scratch folder they discard.
  for (const auto& sec : spec->sections)
    if (sec.kind == romopt::exec::Executor::kKind) ctx.executor = romopt::exec::create_executor(exp);
  const bool root = !ctx.executor || ctx.executor->is_root();
  if (!root) {
    ctx.quiet = true;
    out = (std::filesystem::temp_directory_path() / ("romopt-rank-" + std::to_string(::getpid()))).string();
  }

  romopt::io::ResultDir result(out);
  result.write_text("experiment.json", text);
  const auto start = std::chrono::steady_clock::now();
  const std::string started = utc_now();
  if (!ctx.quiet) std::cerr << "romopt: running study '" << exp.study << "' from " << file << "\n";
  int code = 0;
  try {
    code = spec->run(exp, result, ctx);
  } catch (const romopt::InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw romopt::StudyError("study '" + exp.study + "' failed: " + e.what());
  }
  if (!root) return code;  // the scratch folder is removed with `result`
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.write_json("run.json", {{"romopt_version", ROMOPT_VERSION},
                                 {"study", exp.study},
                                 {"experiment", file},
                                 {"started_utc", started},
                                 {"wall_time_s", seconds},
                                 {"exit_code", code}});
  result.commit();
  if (!ctx.quiet) std::cerr << "romopt: wrote " << out << " (" << seconds << " s)\n";
  if (code != 0) std::cerr << "romopt: part of study '" << exp.study << "' failed; see " << out << "/result.json\n";
  std::cout << out << "\n";
  return code;
}

}  // namespace

ROMOPT_CLI_COMMAND("run", "run an experiment's study and write its result folder",
                   "usage: romopt run FILE [--out DIR] [--resume DIR] [--quiet]\n\n"
                   "Validates FILE, runs its study and writes the result folder DIR\n"
                   "(default results/<FILE stem>): result.json, tables, plots and a copy of the\n"
                   "experiment. The folder appears atomically when the study ends. --resume DIR\n"
                   "continues a checkpointed run (studies that checkpoint). Exit 0 on success,\n"
                   "1 if the study failed, 2 on bad input.\n\n"
                   "With \"executor\": {\"plugin\": \"mpi\"} in FILE, `mpirun -n K romopt run FILE`\n"
                   "spreads the inner solves over K ranks; only rank 0 writes DIR and prints.\n",
                   run_run)
