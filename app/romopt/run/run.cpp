#include "romopt/run/run.h"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <regex>
#include <system_error>
#include <utility>
#include <vector>

#include "romopt/common/error.h"
#include "romopt/exec/executor.h"
#include "romopt/experiment/experiment.h"
#include "romopt/io/json_file.h"
#include "romopt/io/result_dir.h"
#include "romopt/study/study.h"

namespace romopt::run {

namespace {

namespace fs = std::filesystem;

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

}  // namespace

std::string leftover_of(std::string dir) {
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  const fs::path p(dir);
  static const std::regex kLeftover(R"((.+)\.(partial-[A-Za-z0-9]{6}|checkpoint))");
  std::smatch m;
  const std::string name = p.filename().string();
  if (!std::regex_match(name, m, kLeftover)) return "";
  return (p.parent_path() / m[1].str()).string();
}

int run_experiment(const RunRequest& request) {
  const std::string& file = request.file;
  const std::string text = io::read_text_file(file);
  auto exp = study::parse_experiment(text, file);
  // bad input is refused here, before the result folder or any work (the checks of `validate`)
  const study::RunStart run_start = study::start_run(exp);
  const auto* spec = run_start.spec;
  std::string out = request.out.value_or("");
  if (out.empty() && request.resume) {
    // resuming a killed run's leftover (R.partial-XXXXXX, R.checkpoint) writes R
    const std::string r = leftover_of(*request.resume);
    out = r.empty() ? *request.resume : r;
  }
  if (out.empty()) out = "results/" + fs::path(file).stem().string();

  study::RunContext ctx;
  ctx.quiet = request.quiet;
  ctx.resume_dir = request.resume.value_or("");
  // A finished run's folder, or the live checkpoint folder a killed run leaves beside it.
  if (!ctx.resume_dir.empty() && !fs::is_directory(ctx.resume_dir) && !fs::is_directory(ctx.resume_dir + ".checkpoint"))
    throw InputError("--resume " + ctx.resume_dir,
                     "no such result folder (nor " + ctx.resume_dir + ".checkpoint) to resume from");

  // A study with an executor gets it from start_run, before any output: under mpirun the ranks
  // other than 0 run the study silently into a scratch folder they discard.
  ctx.executor = run_start.executor;
  const bool root = !ctx.executor || ctx.executor->is_root();
  if (!root) {
    ctx.quiet = true;
    out = (fs::temp_directory_path() / ("romopt-rank-" + std::to_string(::getpid()))).string();
  }

  io::ResultDir result(out);
  result.write_text("experiment.json", text);
  const auto start = std::chrono::steady_clock::now();
  const std::string started = utc_now();
  if (!ctx.quiet) std::cerr << "romopt: running study '" << exp.study << "' from " << file << "\n";
  int code = 0;
  try {
    code = spec->run(exp, result, ctx);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw StudyError("study '" + exp.study + "' failed: " + e.what());
  }
  if (!root) return code;  // the scratch folder is removed with `result`
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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

}  // namespace romopt::run
