#include "romopt/study/evaluate_study.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <set>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/exec/executor.h"
#include "romopt/io/atomic_file.h"
#include "romopt/io/json_file.h"
#include "romopt/io/json_values.h"
#include "romopt/io/plot.h"
#include "romopt/io/progress.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/robot/robot.h"
#include "romopt/study/checkpoint_fingerprint.h"
#include "romopt/study/closed_loop_run.h"
#include "romopt/study/create_executor.h"
#include "romopt/study/simulate_study.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/trajopt/walking_solution.h"
#include "romopt/trajopt/warm_start.h"
#include "romopt/viewer/viewer.h"

namespace romopt::study {

namespace {

namespace fs = std::filesystem;
using namespace romopt::trajopt;
using nlohmann::json;

constexpr const char* kCheckpointSchema = "romopt.evaluate.checkpoint/1";
constexpr const char* kTrajopt = "trajopt";
constexpr const char* kClosedLoop = "closed_loop";


/// FNV-1a of a file's bytes (the fingerprint of a ROM file: a resumed run must use the same model).
std::string file_hash(const std::string& path) {
  const std::string text = io::read_text_file(path);
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::ostringstream o;
  o << std::hex << std::setw(16) << std::setfill('0') << h;
  return o.str();
}

struct Axis {
  int parameter = 0;  ///< index into Task::parameter_names()
  std::vector<double> values;
  std::string name() const { return Task::parameter_names()[parameter]; }
  json to_json() const { return {{"parameter", name()}, {"values", values}}; }
};

Axis parse_axis(const json& j, const std::string& at) {
  if (!j.is_object()) throw InputError(at, "give {\"parameter\": name, \"range\": [lo, hi], \"points\": n} or {\"parameter\": name, \"values\": [...]}");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "parameter" && it.key() != "range" && it.key() != "points" && it.key() != "values")
      throw InputError(at + "/" + it.key(), "unknown key (known: parameter, range, points, values)");
  Axis a;
  if (!j.contains("parameter") || !j["parameter"].is_string())
    throw InputError(at + "/parameter", "give the task parameter of this axis (stride_length, pelvis_height, ground_incline, turning_rate, duration)");
  const std::string p = j["parameter"].get<std::string>();
  a.parameter = -1;
  for (int i = 0; i < Task::kNumParameters; ++i)
    if (p == Task::parameter_names()[i]) a.parameter = i;
  if (a.parameter < 0)
    throw InputError(at + "/parameter", "unknown task parameter '" + p + "' (known: stride_length, pelvis_height, ground_incline, turning_rate, duration)");
  if (j.contains("values")) {
    if (j.contains("range") || j.contains("points")) throw InputError(at, "give either values or range and points");
    if (!j["values"].is_array() || j["values"].empty()) throw InputError(at + "/values", "give a non-empty list of numbers");
    for (size_t i = 0; i < j["values"].size(); ++i) {
      if (!j["values"][i].is_number()) throw InputError(at + "/values/" + std::to_string(i), "must be a number");
      if (const std::string why = Task::parameter_issue(a.parameter, j["values"][i].get<double>()); !why.empty())
        throw InputError(at + "/values/" + std::to_string(i), why);
      a.values.push_back(j["values"][i].get<double>());
    }
  } else {
    if (!j.contains("range") || !j["range"].is_array() || j["range"].size() != 2 || !j["range"][0].is_number() ||
        !j["range"][1].is_number())
      throw InputError(at + "/range", "give [lo, hi] (or values instead)");
    const double lo = j["range"][0].get<double>(), hi = j["range"][1].get<double>();
    if (!(lo <= hi)) throw InputError(at + "/range", "must be [lo, hi] with lo <= hi");
    for (int k = 0; k < 2; ++k)
      if (const std::string why = Task::parameter_issue(a.parameter, k == 0 ? lo : hi); !why.empty())
        throw InputError(at + "/range/" + std::to_string(k), why);
    if (!j.contains("points") || !j["points"].is_number_integer() || j["points"].get<long>() < 1 ||
        j["points"].get<long>() > 1000)
      throw InputError(at + "/points", "give the number of grid points (1 to 1000)");
    const int n = j["points"].get<int>();
    if (n == 1 && lo != hi) throw InputError(at + "/points", "one point needs lo == hi");
    for (int i = 0; i < n; ++i) a.values.push_back(n == 1 ? lo : lo + (hi - lo) * i / (n - 1));
  }
  return a;
}

struct RomEntry {
  std::string name;   ///< "none", "lip" or the file as given
  std::string label;  ///< R1 / R2 / R3
  std::string path;   ///< the ROM file, absolute (R3)
  std::shared_ptr<const rom::Rom> rom;
};

/// C1 job: one constrained trajectory optimization.
///   in:  {rom, task, start: WarmStart with its grid column "i" | null}
///   out: {status, solved, cost, iterations, solve_seconds, start, reason?, solution?}
json trajopt_job(const json& in, const std::shared_ptr<const robot::Robot>& robot, optim::NlpSolver& solver,
                 const WalkingOptions& options, const std::vector<RomEntry>& roms, bool shift) {
  const Task t = Task::from_json(in.at("task"), "job");
  const auto& r = roms.at(in.at("rom").get<size_t>());
  WalkingProblem problem(robot, t, options, r.rom);
  NominalGait nominal(problem);  // the cold start and the warm start's move (one IK for both)
  const Eigen::VectorXd nominal_q = shift ? nominal.configurations() : Eigen::VectorXd();
  WalkingSolution sol;
  std::string start = "nominal gait";
  double seconds = 0;
  int iterations = 0;
  bool tried_warm = false;
  if (!in.at("start").is_null()) {
    const WarmStart w = WarmStart::from_json(in.at("start"), "job/start");
    if (w.fits(problem)) {
      sol = solve_walking(problem, solver, w.start_for(problem, nominal_q));
      seconds += sol.solve_seconds;
      iterations += sol.result.iterations;
      tried_warm = true;
      start = "column ";
      start += std::to_string(in.at("start").at("i").get<int>());
      start += " of this row";
    }
  }
  if (!tried_warm || !sol.solved) {
    if (tried_warm) {
      std::string m = "nominal gait (the warm start from ";
      m += start;
      m += " ended ";
      m += optim::to_string(sol.result.status);
      m += ")";
      start = m;
    }
    sol = solve_walking(problem, solver, optim::NlpStart(nominal.x()));
    seconds += sol.solve_seconds;
    iterations += sol.result.iterations;
  }
  json out = {{"status", sol.solved ? "ok" : "failed"},
              {"solver_status", optim::to_string(sol.result.status)},
              {"solved", sol.solved},
              {"cost", sol.solved ? json(sol.cost) : json(nullptr)},
              {"iterations", iterations},
              {"solve_seconds", seconds},
              {"start", start},
              {"constraint_violation", sol.violation.max}};
  if (!sol.solved) {
    std::string why = "trajectory optimization ";
    why += optim::to_string(sol.result.status);
    if (!sol.result.message.empty()) why += ": " + sol.result.message;
    out["reason"] = why;
  } else {
    out["solution"] = WarmStart::of(t, sol.result, nominal_q).to_json();
    // the gait for the task's viewer page (taken out of the entry before it is stored)
    viewer::Motion m = viewer::stride_motion(
        problem, sol.result.x,
        r.label + " " + (r.name == "none" ? std::string("full model") : r.name == "lip" ? std::string("LIP")
                                                                         : fs::path(r.name).stem().string()));
    m.info = {{"cost", sol.cost}};
    out["viewer"] = {{"motion", viewer::motion_data(*robot, m)}, {"terrain", viewer::stride_terrain(problem)}};
  }
  return out;
}

/// The `simulate` experiment of one grid task and ROM (C2): the controller's ROM is the LIP by its
/// bases or the file by its path.
json c2_experiment(const experiment::Experiment& exp, const ClosedLoopSettings& cl, const RomEntry& r,
                   const LipRomConfig& lip, const Task& t) {
  const json rom = r.name == "lip" ? json{{"rom", "lip"}, {"lip_embedding_order", lip.embedding_order},
                                          {"lip_dynamics_order", lip.dynamics_order}}
                                   : json{{"rom", r.path}};
  return closed_loop_experiment(exp, cl, rom, t,
                                "evaluate: closed loop with " + r.label + " (" + r.name + ") at " + t.to_json().dump());
}

std::string key(const std::string& eval, size_t rom, int i, int j) {
  std::string k = eval;
  k += "|";
  k += std::to_string(rom);
  k += "|";
  k += std::to_string(i);
  k += "|";
  k += std::to_string(j);
  return k;
}

/// A CSV field's text without double quotes (the field is quoted).
std::string quoted(std::string s) {
  for (char& c : s)
    if (c == '"' || c == '\n') c = '\'';
  return s;
}

std::string csv_number(const json& v) {
  if (!v.is_number()) return "";
  std::ostringstream o;
  o << std::setprecision(10) << v.get<double>();
  return o.str();
}

/// The settings as the run uses them: read and checked before anything is solved or simulated.
struct EvaluateInput {
  Axis ax, ay;
  Task fixed;
  bool do_c1 = false, do_c2 = false, warm = true, shift = true;
  LipRomConfig lip;
  ClosedLoopSettings cl;
  std::shared_ptr<const robot::Robot> robot;
  std::vector<RomEntry> roms;
  json rom_hashes;  ///< the R3 files' hashes (the checkpoint's fingerprint)
  int r2 = -1;               ///< the LIP's index in `roms`
  std::vector<size_t> r3s;   ///< the ROM files' indices in `roms`
  std::shared_ptr<optim::NlpSolver> solver;  ///< C1's
  WalkingOptions options;                    ///< C1's
  /// The task at grid point (i, j).
  Task task_at(int i, int j) const {
    Task t = fixed;
    t.set_parameter(ax.parameter, ax.values[i]);
    t.set_parameter(ay.parameter, ay.values[j]);
    return t;
  }
};

EvaluateInput read_evaluate(const experiment::Experiment& exp) {
  const std::string at = exp.file + ":/settings";
  const auto& st = exp.settings;
  EvaluateInput in;
  const json& g = st["grid"];
  for (auto it = g.begin(); it != g.end(); ++it)
    if (it.key() != "x" && it.key() != "y") throw InputError(at + "/grid/" + it.key(), "unknown (known: x, y)");
  if (!g.contains("x") || !g.contains("y")) throw InputError(at + "/grid", "give both axes, x and y");
  in.ax = parse_axis(g["x"], at + "/grid/x");
  in.ay = parse_axis(g["y"], at + "/grid/y");
  const Axis &ax = in.ax, &ay = in.ay;
  if (ax.parameter == ay.parameter) throw InputError(at + "/grid/y/parameter", "the two axes must vary different parameters");
  in.fixed = Task::from_json(st["task"], at + "/task");
  std::set<std::string> evals;
  for (size_t k = 0; k < st["evaluations"].size(); ++k) {
    const auto& e = st["evaluations"][k];
    if (!e.is_string() || (e != kTrajopt && e != kClosedLoop))
      throw InputError(at + "/evaluations/" + std::to_string(k), "must be \"trajopt\" or \"closed_loop\"");
    evals.insert(e.get<std::string>());
  }
  if (evals.empty()) throw InputError(at + "/evaluations", "give \"trajopt\" and/or \"closed_loop\"");
  const bool do_c1 = in.do_c1 = evals.count(kTrajopt) > 0, do_c2 = in.do_c2 = evals.count(kClosedLoop) > 0;
  if (do_c1 && !exp.has("solver")) throw InputError(exp.file + ":/solver", "\"trajopt\" needs a solver section (e.g. ipopt)");
  if (do_c2 && !exp.has("simulator")) throw InputError(exp.file + ":/simulator", "\"closed_loop\" needs a simulator section (e.g. bullet)");
  if (do_c2 && !exp.has("controller")) throw InputError(exp.file + ":/controller", "\"closed_loop\" needs a controller section (rom_mpc)");
  if (do_c2 && !exp.section("controller").options.contains("rom"))
    throw InputError(exp.file + ":/controller", "the controller has no \"rom\" option (use rom_mpc)");
  const LipRomConfig lip = in.lip = LipRomConfig::from_json(st["lip"], at + "/lip");
  in.cl = parse_closed_loop(st["closed_loop"], at + "/closed_loop");
  in.warm = st["warm_start"].get<bool>();
  in.shift = st["warm_start_shift"].get<bool>();

  in.robot = exp.create<robot::Robot>("robot");
  const std::shared_ptr<const robot::Robot>& robot = in.robot;
  std::vector<RomEntry>& roms = in.roms;
  json& rom_hashes = in.rom_hashes;
  rom_hashes = json::array();
  int& r2 = in.r2;
  for (size_t k = 0; k < st["rom"].size(); ++k) {
    const std::string where = at + "/rom/" + std::to_string(k);
    if (!st["rom"][k].is_string()) throw InputError(where, "must be \"none\", \"lip\" or a ROM file");
    const std::string n = st["rom"][k].get<std::string>();
    RomEntry e{n, "", "", nullptr};
    if (n == "none") {
      e.label = "R1";
    } else if (n == "lip") {
      if (r2 >= 0) throw InputError(where, "\"lip\" is given twice");
      r2 = static_cast<int>(k);
      e.label = "R2";
      e.rom = std::make_shared<const rom::Rom>(lip_rom(*robot, lip));
    } else {
      // relative to the working directory, else to the experiment's folder
      fs::path p(n);
      if (p.is_relative() && !fs::exists(p)) p = fs::path(exp.file).parent_path() / p;
      if (!fs::exists(p)) throw InputError(where, "ROM file '" + n + "' not found (relative paths: from the working directory or the experiment's folder)");
      e.path = fs::absolute(p).lexically_normal().string();
      e.label = "R3";
      auto r = std::make_shared<const rom::Rom>(rom::Rom::load(e.path));
      if (!r->robot.empty() && r->robot != robot->spec().name)
        throw InputError(e.path, "this ROM is for robot '" + r->robot + "', the experiment's robot is '" + robot->spec().name + "'");
      e.rom = r;
      rom_hashes.push_back({{"file", n}, {"fnv1a", file_hash(e.path)}});
    }
    roms.push_back(std::move(e));
  }
  if (r2 < 0) throw InputError(at + "/rom", "include \"lip\" (R2): the ratios are R3/R2");
  std::vector<size_t>& r3s = in.r3s;
  for (size_t k = 0; k < roms.size(); ++k)
    if (roms[k].label == "R3") r3s.push_back(k);
  if (r3s.empty()) throw InputError(at + "/rom", "give at least one ROM file (R3) to compare with the LIP");

  in.options = WalkingOptions::defaults_for(*robot);
  if (do_c1) {
    in.solver = exp.create<optim::NlpSolver>("solver");
    in.options.apply_json(st["trajopt"], *robot, at + "/trajopt");
    // each problem's own checks (the robot, the options, a ROM's inputs) do not depend on the task
    for (const RomEntry& r : roms) WalkingProblem check(robot, in.task_at(0, 0), in.options, r.rom);
  }
  return in;
}

/// One evaluation's table from its grid results (`done`, keyed by key()): per grid point the
/// results, the ratios R3/R2, tasks gained and lost (C2 also per metre walked and the speed
/// ratio); per R3 the counts, the largest reduction and the mean ratios; and the CSV.
struct EvaluationTable {
  json evaluation;  ///< {"points": [...], "summary": {...}}
  std::string csv;
};

EvaluationTable tabulate(const std::string& eval, const json& done, const EvaluateInput& in) {
  const Axis &ax = in.ax, &ay = in.ay;
  const std::vector<RomEntry>& roms = in.roms;
  const int r2 = in.r2;
  const std::vector<size_t>& r3s = in.r3s;
  const int nx = static_cast<int>(ax.values.size()), ny = static_cast<int>(ay.values.size());
  auto task_at = [&in](int i, int j) { return in.task_at(i, j); };
  json points = json::array();
  json summary = json::object();
  std::map<size_t, json> best;  // per R3: {ratio, i, j}
  std::map<size_t, std::array<int, 4>> counts;  // both, gained, lost, neither
  std::ostringstream csv;
  csv << "i,j," << ax.name() << "," << ay.name() << ",rom,setting,status,cost,iterations,seconds,ratio_to_lip,gained,lost,reason\n";
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      json p = {{"i", i}, {"j", j}, {"task", task_at(i, j).to_json()}};
      json res = json::object(), ratios = json::object(), gained = json::object(), lost = json::object();
      json per_metre = json::object(), speed = json::object();  // C2: per metre walked, measured speeds
      const json& e2 = done.at(key(eval, static_cast<size_t>(r2), i, j));
      const bool ok2 = e2.value("status", "") == "ok";
      for (size_t r = 0; r < roms.size(); ++r) {
        if (eval == kClosedLoop && roms[r].label == "R1") continue;
        const json& e = done.at(key(eval, r, i, j));
        res[roms[r].name] = e;
        const bool ok = e.value("status", "") == "ok";
        json ratio = nullptr;
        bool gain = false, loss = false;
        if (roms[r].label == "R3") {
          if (ok && ok2) ratio = e["cost"].get<double>() / e2["cost"].get<double>();
          gain = ok && !ok2;
          loss = !ok && ok2;
          ratios[roms[r].name] = ratio;
          if (eval == kClosedLoop) {
            // where both walk forward (cost_per_metre: at least 5 % of a forward command)
            const json m = e.value("cost_per_metre", json()), m2 = e2.value("cost_per_metre", json());
            const bool forward = ok && ok2 && m.is_number() && m2.is_number();
            per_metre[roms[r].name] = forward ? json(m.get<double>() / m2.get<double>()) : json();
            speed[roms[r].name] = forward ? json(e["speed"]["forward_velocity"].get<double>() /
                                                 e2["speed"]["forward_velocity"].get<double>())
                                          : json();
          }
          gained[roms[r].name] = gain;
          lost[roms[r].name] = loss;
          auto& c = counts[r];
          ++c[ok && ok2 ? 0 : gain ? 1 : loss ? 2 : 3];
          if (ratio.is_number() && (best[r].is_null() || ratio.get<double>() < best[r]["ratio"].get<double>()))
            best[r] = {{"ratio", ratio}, {"i", i}, {"j", j}, {"task", task_at(i, j).to_json()}};
        }
        csv << i << "," << j << "," << ax.values[i] << "," << ay.values[j] << "," << roms[r].name << "," << roms[r].label
            << "," << e.value("status", "") << "," << csv_number(e.value("cost", json())) << ","
            << (e.contains("iterations") ? e["iterations"].dump() : "") << ","
            << csv_number(e.value("solve_seconds", e.value("wall_seconds", json()))) << ","
            << csv_number(ratio) << "," << (roms[r].label == "R3" ? (gain ? "1" : "0") : "") << ","
            << (roms[r].label == "R3" ? (loss ? "1" : "0") : "") << ",\"" << quoted(e.value("reason", "")) << "\"\n";
      }
      p["results"] = res;
      p["ratio"] = ratios;
      if (eval == kClosedLoop) {
        p["ratio_per_metre"] = per_metre;
        p["speed_ratio"] = speed;
      }
      p["gained"] = gained;
      p["lost"] = lost;
      points.push_back(std::move(p));
    }
  for (size_t r : r3s) {
    const auto& c = counts[r];
    json sm = {{"label", roms[r].label}, {"both_succeed", c[0]}, {"gained", c[1]}, {"lost", c[2]}, {"neither", c[3]}};
    if (!best[r].is_null()) {
      sm["min_ratio"] = best[r]["ratio"];
      sm["max_reduction"] = 1.0 - best[r]["ratio"].get<double>();
      sm["max_reduction_at"] = {{"i", best[r]["i"]}, {"j", best[r]["j"]}, {"task", best[r]["task"]}};
      double sum = 0;
      int n = 0;
      for (const auto& p : points)
        if (p["ratio"][roms[r].name].is_number()) {
          sum += p["ratio"][roms[r].name].get<double>();
          ++n;
        }
      sm["mean_ratio"] = sum / n;
      // C2 also per metre walked and as measured speed R3/R2, over the tasks both walk: a ROM
      // that falls short of the command is cheaper per second partly for walking slower
      for (const char* k : {"ratio_per_metre", "speed_ratio"}) {
        double m = 0;
        int c = 0;
        for (const auto& pt : points)
          if (pt.contains(k) && pt[k].value(roms[r].name, json()).is_number()) {
            m += pt[k][roms[r].name].get<double>();
            ++c;
          }
        if (c > 0) sm[std::string("mean_") + k] = m / c;
      }
    } else {
      sm["max_reduction"] = nullptr;
    }
    summary[roms[r].name] = sm;
  }
  return {{{"points", points}, {"summary", summary}}, csv.str()};
}

/// A resumed run's state: the checkpoint with the most results of the two places one can be
/// (the finished result's checkpoint.json, or the live one beside a killed run's folder), refused
/// unless made with the same settings, plugins and ROM files (`fp`); and its kept closed-loop
/// runs copied into this run's live folder.
void resume_from(const std::string& resume_dir, const json& fp, bool root, bool quiet, const std::string& live_dir,
                 json& done, json& warm_pool) {
  json best;
  for (const std::string& c : {resume_dir + "/checkpoint.json", fs::absolute(resume_dir).string() + ".checkpoint/checkpoint.json"})
    if (fs::exists(c)) {
      json j = io::read_json_file(c);
      if (j.value("schema", "") != kCheckpointSchema) throw InputError(c, "not an evaluate checkpoint");
      if (best.is_null() || j["done"].size() > best["done"].size()) best = j;
    }
  if (best.is_null()) throw InputError("--resume " + resume_dir, "no checkpoint.json there (nor in " + resume_dir + ".checkpoint)");
  if (!fingerprints_match(best["fingerprint"], fp, evaluate_study().settings))
    throw InputError("--resume " + resume_dir,
                     "the checkpoint was made with other settings, plugins or ROM files (only plot may change)");
  done = best["done"];
  warm_pool = best["warm"];
  if (!quiet) std::cerr << "evaluate: resuming with " << done.size() << " grid results done\n";
  // the kept closed-loop runs of the resumed run (a finished result, or another live checkpoint)
  if (root)
    for (const std::string& c : {resume_dir + "/closed_loop", fs::absolute(resume_dir).string() + ".checkpoint/closed_loop"})
      if (fs::exists(c) && fs::weakly_canonical(c) != fs::weakly_canonical(live_dir + "/closed_loop")) {
        fs::create_directories(live_dir + "/closed_loop");
        fs::copy(c, live_dir + "/closed_loop", fs::copy_options::recursive | fs::copy_options::skip_existing);
      }
}

/// result.json's content (without the viewer pages).
json evaluate_result(const experiment::Experiment& exp, const EvaluateInput& in, json evaluations,
                     const exec::Executor& executor, long job_errors) {
  json rom_list = json::array();
  for (const auto& r : in.roms)
    rom_list.push_back({{"name", r.name}, {"label", r.label}, {"path", r.path.empty() ? json(nullptr) : json(r.path)}});
  json result = {{"schema", "romopt.evaluate/1"},
                 {"robot", in.robot->spec().name},
                 {"grid", {{"x", in.ax.to_json()}, {"y", in.ay.to_json()}, {"fixed_task", in.fixed.to_json()}}},
                 {"roms", rom_list},
                 {"reference", in.roms[in.r2].name},
                 {"evaluations", std::move(evaluations)},
                 {"executor", {{"plugin", exp.has("executor") ? exp.section("executor").plugin : kDefaultExecutor},
                               {"workers", executor.workers()}}},
                 {"warm_start", in.warm ? "C1: each (row, ROM) from the same ROM's latest solved column of its row; "
                                          "the first column, and a failed warm start, from the nominal gait"
                                        : "none (nominal gait)"},
                 {"job_errors", job_errors}};
  if (in.do_c1) result["trajopt_options"] = in.options.to_json();
  return result;
}

/// The viewer: per task of the grid, its C1 gaits (one per ROM) in gaits/<i>_<j>.html; the pages
/// written, by task.
json write_gait_pages(const robot::Robot& robot, const std::map<std::string, std::map<size_t, json>>& gaits,
                      const json& terrain, io::ResultDir& out) {
  json pages = json::object();
  for (const auto& [g, by_rom] : gaits) {
    viewer::Scene sc;
    sc.title = "evaluate " + robot.spec().name + ": task " + g;
    sc.terrain = terrain.value(g, json());
    json motions = json::array();
    for (const auto& [r, m] : by_rom) motions.push_back(m);
    if (viewer::write_viewer_data(out.path("gaits/" + g + ".html"), viewer::scene_data(robot, sc, motions), {"three.min.js"}))
      pages[g] = "gaits/" + g + ".html";
  }
  return pages;
}

}  // namespace

StudySpec evaluate_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "evaluate";
  s.description = "cost landscapes over a task grid: ROM-constrained trajectory optimization (C1) and closed-loop "
                  "simulation (C2), ratios R3/R2, tasks gained and lost (paper Fig. 7)";
  s.sections = {{"robot", "robot", true, "the robot"},
                {"solver", "nlp_solver", false, "the NLP solver of the trajectory optimizations (for \"trajopt\")"},
                {"simulator", "simulator", false, "the physics engine (for \"closed_loop\")"},
                {"controller", "controller", false,
                 "the ROM controller (for \"closed_loop\"; e.g. rom_mpc; its \"rom\" option is set per ROM)"},
                {"executor", "executor", false,
                 "where the grid's solves run: processes (default, one worker per core), mpi, serial"}};
  s.settings = {
      {"grid", OptionType::kObject, json::object(),
       "the two task axes {\"x\": axis, \"y\": axis}; an axis is {\"parameter\": name, \"range\": [lo, hi], "
       "\"points\": n} or {\"parameter\": name, \"values\": [...]}"},
      {"task", OptionType::kObject, json::object(),
       "the other task entries (stride_length, pelvis_height, ground_incline, turning_rate, duration; missing: "
       "0, free, 0, 0, 0.35 s)"},
      {"rom", OptionType::kArray, json::array({"lip"}),
       "the ROMs: \"lip\" (R2, required), one or more ROM files (R3), optionally \"none\" (R1, C1 only)"},
      {"lip", OptionType::kObject, json::object(),
       "bases of the LIP ROM: {\"embedding_order\": 2, \"dynamics_order\": 2}"},
      {"evaluations", OptionType::kArray, json::array({kTrajopt}), "\"trajopt\" (C1) and/or \"closed_loop\" (C2)"},
      {"trajopt", OptionType::kObject, json::object(), "transcription and cost options (docs/trajopt.md)"},
      {"warm_start", OptionType::kBool, true,
       "C1: start each solve from the same ROM's solution at the previous column of its row (x axis)"},
      {"warm_start_shift", OptionType::kBool, true,
       "C1: move a warm start's knot configurations by the nominal gait's change between the two tasks "
       "(docs/trajopt.md)"},
      {"closed_loop", OptionType::kObject, json::object(),
       "C2: {duration: 12, command_start: 1.5, record_rate: 20, keep_runs: true, fall_height, speed_window, "
       "pelvis_height, gait_criteria} (docs/evaluation.md)"},
      {"plot", OptionType::kBool, true, "draw the heat maps"},
  };
  s.check = [](const experiment::Experiment& exp) {
    const EvaluateInput in = read_evaluate(exp);
    if (!in.do_c2) return;
    // every closed-loop run's simulate experiment, as its job will read it
    std::vector<experiment::Experiment> runs;
    for (size_t i = 0; i < in.ax.values.size(); ++i)
      for (size_t j = 0; j < in.ay.values.size(); ++j)
        for (const RomEntry& r : in.roms)
          if (r.label != "R1")
            runs.push_back(study::parse_experiment(
                c2_experiment(exp, in.cl, r, in.lip, in.task_at(static_cast<int>(i), static_cast<int>(j))).dump(),
                exp.file + " (closed_loop " + std::to_string(i) + "_" + std::to_string(j) + ", " + r.label + ")"));
    check_simulate_runs(runs);
  };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const std::string at = exp.file + ":/settings";
    const auto& st = exp.settings;
    const std::shared_ptr<exec::Executor> executor = ctx.executor ? ctx.executor : create_executor(exp);
    const bool root = executor->is_root();
    const bool quiet = ctx.quiet || !root;

    // --- settings
    const EvaluateInput in = read_evaluate(exp);
    const Axis &ax = in.ax, &ay = in.ay;
    const bool do_c1 = in.do_c1, do_c2 = in.do_c2, warm = in.warm, shift = in.shift;
    const LipRomConfig& lip = in.lip;
    const ClosedLoopSettings& cl = in.cl;
    const std::shared_ptr<const robot::Robot> robot = in.robot;
    const std::vector<RomEntry>& roms = in.roms;
    const json& rom_hashes = in.rom_hashes;
    const std::shared_ptr<optim::NlpSolver> solver = in.solver;
    const WalkingOptions& options = in.options;
    const int nx = static_cast<int>(ax.values.size()), ny = static_cast<int>(ay.values.size());
    auto task_at = [&in](int i, int j) { return in.task_at(i, j); };

    // --- checkpoint (the live one beside the result survives a killed run)
    json fp_settings = st;
    fp_settings.erase("plot");
    const json fp = {{"robot", exp.raw.value("robot", json())},         {"solver", exp.raw.value("solver", json())},
                     {"simulator", exp.raw.value("simulator", json())}, {"controller", exp.raw.value("controller", json())},
                     {"settings", fp_settings},                          {"rom_files", rom_hashes}};
    const std::string live_dir = fs::absolute(out.out()).string() + ".checkpoint";
    const std::string live = live_dir + "/checkpoint.json";
    json done = json::object();  // key(eval, rom, i, j) -> entry
    json warm_pool = json::object();  // "rom|j" -> Warm (the row's latest solution)
    if (!ctx.resume_dir.empty()) resume_from(ctx.resume_dir, fp, root, quiet, live_dir, done, warm_pool);
    auto checkpoint = [&]() {
      if (!root) return;
      fs::create_directories(live_dir);
      io::write_json_atomic(live, {{"schema", kCheckpointSchema}, {"fingerprint", fp}, {"done", done}, {"warm", warm_pool}}, -1);
    };

    long n_r1 = 0;
    for (const auto& r : roms) n_r1 += r.label == "R1";
    const long cells = static_cast<long>(nx) * ny;
    const long total = (do_c1 ? cells * static_cast<long>(roms.size()) : 0) +
                       (do_c2 ? cells * (static_cast<long>(roms.size()) - n_r1) : 0);
    io::Progress progress("evaluate " + robot->spec().name, total, quiet);
    long job_errors = 0;
    auto count_done = [&]() { return static_cast<long>(done.size()); };
    // C1 gaits for the viewer pages, "i_j" -> {terrain, motions by ROM index} (this run's solves only)
    std::map<std::string, std::map<size_t, json>> gaits;
    json gait_terrain = json::object();
    const int batch = std::max(1, executor->workers());

    // Runs `inputs` in batches of one job per worker; `finish(k, result)` stores each.
    auto run_batches = [&](const std::vector<json>& inputs, const exec::Job& job,
                           const std::function<void(size_t, const exec::JobResult&)>& finish) {
      for (size_t b = 0; b < inputs.size(); b += batch) {
        const size_t e = std::min(inputs.size(), b + batch);
        const std::vector<json> part(inputs.begin() + static_cast<long>(b), inputs.begin() + static_cast<long>(e));
        const auto results = executor->map(part, job);
        for (size_t k = 0; k < results.size(); ++k) finish(b + k, results[k]);
        checkpoint();
      }
    };
    auto progress_line = [&](const std::string& eval, const json& in, const json& res) {
      std::ostringstream m;
      m << eval << " (" << in.at("i").get<int>() << "," << in.at("j").get<int>() << ") " << roms[in.at("rom").get<size_t>()].label
        << ": " << res.value("status", "?");
      if (res.contains("cost") && res["cost"].is_number()) m << ", cost " << std::setprecision(6) << res["cost"].get<double>();
      progress.update(count_done(), m.str());
    };

    // --- C1: waves along x; in wave i every (row, ROM) warm-starts from its row's latest solution
    if (do_c1) {
      const exec::Job job = [&robot, &solver, &options, &roms, shift](const json& in) {
        return trajopt_job(in, robot, *solver, options, roms, shift);
      };
      for (int i = 0; i < nx; ++i) {
        std::vector<json> inputs;
        for (int j = 0; j < ny; ++j)
          for (size_t r = 0; r < roms.size(); ++r) {
            if (done.contains(key(kTrajopt, r, i, j))) continue;
            const std::string wk = std::to_string(r) + "|" + std::to_string(j);
            json start = warm && warm_pool.contains(wk) ? warm_pool[wk] : json(nullptr);
            inputs.push_back({{"i", i}, {"j", j}, {"rom", r}, {"task", task_at(i, j).to_json()}, {"start", start}});
          }
        run_batches(inputs, job, [&](size_t k, const exec::JobResult& res) {
          const json& in = inputs[k];
          const size_t r = in["rom"].get<size_t>();
          const int j = in["j"].get<int>();
          json entry;
          if (!res.ok) {
            ++job_errors;
            entry = {{"status", "failed"}, {"reason", "the job failed: " + res.error}, {"cost", nullptr}};
          } else {
            entry = res.output;
            if (entry.contains("viewer")) {
              const std::string g = std::to_string(in["i"].get<int>()) + "_" + std::to_string(j);
              gaits[g][r] = std::move(entry["viewer"]["motion"]);
              gait_terrain[g] = std::move(entry["viewer"]["terrain"]);
              entry.erase("viewer");
            }
            if (entry.contains("solution")) {
              json w = entry["solution"];
              w["i"] = in["i"];
              warm_pool[std::to_string(r) + "|" + std::to_string(j)] = w;
              entry.erase("solution");
            }
          }
          done[key(kTrajopt, r, in["i"].get<int>(), j)] = entry;
          progress_line(kTrajopt, in, entry);
        });
      }
    }

    // --- C2: independent runs
    if (do_c2) {
      std::vector<json> inputs;
      for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j)
          for (size_t r = 0; r < roms.size(); ++r) {
            if (roms[r].label == "R1" || done.contains(key(kClosedLoop, r, i, j))) continue;
            std::string rel = "closed_loop/";
            rel += roms[r].label;
            rel += '_';
            rel += std::to_string(r);
            rel += "_x";
            rel += std::to_string(i);
            rel += "_y";
            rel += std::to_string(j);
            inputs.push_back({{"i", i}, {"j", j}, {"rom", r},
                              {"experiment", c2_experiment(exp, cl, roms[r], lip, task_at(i, j))},
                              {"name", exp.file + " (closed_loop " + rel + ")"},
                              {"dir", live_dir + "/" + rel},
                              {"rel_dir", rel}});
          }
      const bool keep = cl.keep_runs;
      const exec::Job job = [keep](const json& in) { return closed_loop_job(in, keep); };
      run_batches(inputs, job, [&](size_t k, const exec::JobResult& res) {
        const json& in = inputs[k];
        json entry;
        if (!res.ok) {
          ++job_errors;
          entry = {{"status", "failed"}, {"reason", "the job failed: " + res.error}, {"cost", nullptr}};
        } else {
          entry = res.output;
        }
        done[key(kClosedLoop, in["rom"].get<size_t>(), in["i"].get<int>(), in["j"].get<int>())] = entry;
        progress_line(kClosedLoop, in, entry);
      });
    }
    progress.finish();
    if (!root) return 0;

    // --- results: per evaluation the grid, ratios, gained / lost, the largest reduction
    json evaluations = json::object();
    for (const std::string eval : {kTrajopt, kClosedLoop}) {
      if (!(eval == kTrajopt ? do_c1 : do_c2)) continue;
      EvaluationTable t = tabulate(eval, done, in);
      evaluations[eval] = std::move(t.evaluation);
      out.write_text(eval + ".csv", t.csv);
    }
    json result = evaluate_result(exp, in, std::move(evaluations), *executor, job_errors);
    if (const json pages = write_gait_pages(*robot, gaits, gait_terrain, out); !pages.empty()) result["gait_pages"] = pages;
    out.write_json("result.json", result);
    io::write_json_atomic(out.path("checkpoint.json"), {{"schema", kCheckpointSchema}, {"fingerprint", fp}, {"done", done}, {"warm", warm_pool}}, -1);
    if (do_c2 && cl.keep_runs && fs::exists(live_dir + "/closed_loop")) {
      fs::copy(live_dir + "/closed_loop", out.path("closed_loop"), fs::copy_options::recursive);
      if (const auto three = viewer::three_js()) io::write_file_atomic(out.path("closed_loop/three.min.js"), *three);
    }
    if (st["plot"].get<bool>()) io::run_plot("evaluate.py", {out.path("result.json"), out.path("")});
    std::error_code ec;
    fs::remove_all(live_dir, ec);
    return job_errors > 0 ? kExitStudyFailed : 0;
  };
  return s;
}

}  // namespace romopt::study
