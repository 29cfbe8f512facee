// romopt run FILE [--out DIR] [--resume DIR] [--quiet]: runs an experiment's study.
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <regex>
#include <system_error>
#include <unistd.h>

#include <utility>
#include <vector>

#include "command.h"
#include "romopt/common/error.h"
#include "romopt/exec/executor.h"
#include "romopt/experiment/experiment.h"
#include "romopt/io/json_file.h"
#include "romopt/study/study.h"

namespace {

namespace fs = std::filesystem;

/// R for what a killed run of `--out R` leaves behind: its result folder under assembly
/// `R.partial-XXXXXX` (io::ResultDir) or its live checkpoint `R.checkpoint`; "" for any other
/// folder (a finished result is not a leftover).
std::string leftover_of(std::string dir) {
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  const fs::path p(dir);
  static const std::regex kLeftover(R"((.+)\.(partial-[A-Za-z0-9]{6}|checkpoint))");
  std::smatch m;
  const std::string name = p.filename().string();
  if (!std::regex_match(name, m, kLeftover)) return "";
  return (p.parent_path() / m[1].str()).string();
}

/// After a successful resume from a killed run's leftover folder (the result is in place at
/// `out`), that folder is removed: the result holds everything it had. A finished result resumed
/// from, a folder that is `out` or holds it, and any folder after a failed run are kept.
void remove_resumed_leftover(const std::string& resume_dir, const std::string& out, bool quiet) {
  if (leftover_of(resume_dir).empty()) return;
  std::error_code ec;
  const fs::path from = fs::weakly_canonical(fs::absolute(resume_dir), ec);
  if (ec || !fs::is_directory(from, ec)) return;
  const fs::path to = fs::weakly_canonical(fs::absolute(out), ec);
  if (ec) return;
  const std::string f = from.string() + "/", t = to.string() + "/";
  if (t.compare(0, f.size(), f) == 0) return;  // `out` is that folder or inside it
  fs::remove_all(from, ec);
  if (ec)
    std::cerr << "romopt: warning: could not remove " << resume_dir << " (resumed from): " << ec.message() << "\n";
  else if (!quiet)
    std::cerr << "romopt: removed " << resume_dir << " (resumed from; the result is in " << out << ")\n";
}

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
  auto exp = romopt::study::parse_experiment(text, file);
  // bad input is refused here, before the result folder or any work (the checks of `validate`)
  const romopt::study::RunStart run_start = romopt::study::start_run(exp);
  const auto* spec = run_start.spec;
  std::string out = args.value("out").value_or("");
  if (out.empty() && args.value("resume")) {
    // resuming a killed run's leftover (R.partial-XXXXXX, R.checkpoint) writes R
    const std::string r = leftover_of(*args.value("resume"));
    out = r.empty() ? *args.value("resume") : r;
  }
  if (out.empty()) out = "results/" + std::filesystem::path(file).stem().string();

  romopt::study::RunContext ctx;
  ctx.quiet = args.flag("quiet");
  ctx.resume_dir = args.value("resume").value_or("");
  // A finished run's folder, or the live checkpoint folder a killed run leaves beside it.
  if (!ctx.resume_dir.empty() && !std::filesystem::is_directory(ctx.resume_dir) &&
      !std::filesystem::is_directory(ctx.resume_dir + ".checkpoint"))
    throw romopt::InputError("--resume " + ctx.resume_dir, "no such result folder (nor " + ctx.resume_dir +
                                                               ".checkpoint) to resume from");

  // A study with an executor gets it from start_run, before any output: under mpirun the ranks
  // other than 0 run the study silently into a scratch folder they discard.
  ctx.executor = run_start.executor;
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
  if (!ctx.quiet) {
    std::cerr << "romopt: wrote " << out << " (" << seconds << " s)\n";
    // where the main outputs are
    for (const auto& [name, what] : std::vector<std::pair<std::string, std::string>>{
             {"iterations.csv", "cost curve"}, {"model_optimization.png", "cost curve plot"}, {"rom.json", "ROM"},
             {"viewer.html", "viewer"}})
      if (fs::exists(fs::path(out) / name)) std::cerr << "romopt:   " << what << ": " << (fs::path(out) / name).string() << "\n";
    if (fs::exists(fs::path(out) / "viewer.html"))
      std::cerr << "romopt: open the viewer in a browser, or serve it: romopt view " << out << "\n";
  }
  if (code == 0 && !ctx.resume_dir.empty()) remove_resumed_leftover(ctx.resume_dir, out, ctx.quiet);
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
                   "continues a checkpointed run (studies that checkpoint); DIR may be what a\n"
                   "killed run of --out R left, R.partial-XXXXXX or R.checkpoint: the result then\n"
                   "goes to R (unless --out) and, on success, DIR is removed. Exit 0 on success,\n"
                   "1 if the study failed, 2 on bad input.\n\n"
                   "With \"executor\": {\"plugin\": \"mpi\"} in FILE, `mpirun -n K romopt run FILE`\n"
                   "spreads the inner solves over K ranks; only rank 0 writes DIR and prints.\n",
                   run_run)
