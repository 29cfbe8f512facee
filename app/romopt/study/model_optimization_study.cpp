#include "romopt/study/model_optimization_study.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/exec/executor.h"
#include "romopt/io/atomic_file.h"
#include "romopt/io/json_file.h"
#include "romopt/io/json_values.h"
#include "romopt/io/plot.h"
#include "romopt/io/progress.h"
#include "romopt/modelopt/envelope_gradient.h"
#include "romopt/modelopt/step_rule.h"
#include "romopt/optim/nlp_solver.h"
#include "romopt/robot/robot.h"
#include "romopt/study/checkpoint_fingerprint.h"
#include "romopt/study/closed_loop_run.h"
#include "romopt/study/create_executor.h"
#include "romopt/study/simulate_study.h"
#include "romopt/study/gait_library_study.h"
#include "romopt/trajopt/lip_rom.h"
#include "romopt/viewer/viewer.h"
#include "romopt/trajopt/nominal_gait.h"
#include "romopt/trajopt/walking_solution.h"
#include "romopt/trajopt/warm_start.h"

namespace romopt::study {

namespace {

namespace fs = std::filesystem;
using namespace romopt::trajopt;
using nlohmann::json;

constexpr const char* kCheckpointSchema = "romopt.model_optimization.checkpoint/1";
constexpr const char* kValidationDir = "closed_loop_validation";  ///< its ROMs and runs, in the result
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr auto vec_json = io::vector_to_json;
constexpr auto json_vec = io::vector_from_json;
constexpr auto num = io::number_or_null;

/// Everything the run needs to continue exactly where it stopped.
struct State {
  int iteration = 0;  ///< the next iteration to run
  Eigen::VectorXd theta;
  modelopt::StepState step;
  std::mt19937_64 rng;
  std::vector<WarmStart> pool;
  std::map<std::string, double> r1_cost;  ///< by task (its JSON); NaN: R1 failed
  std::vector<WarmStart> r1_pool;         ///< the latest full-model (R1) solutions, oldest first
  json history = json::array();
  bool converged = false;
  json validation = json::array();            ///< closed-loop validations done, in order
  json validation_reference = json::array();  ///< per validation task: its first closed-loop cost (null: none yet)

  json to_json(const json& fingerprint) const {
    std::ostringstream r;
    r << rng;
    json p = json::array(), p1 = json::array();
    for (const auto& w : pool) p.push_back(w.to_json());
    for (const auto& w : r1_pool) p1.push_back(w.to_json());
    json c = json::array();
    for (const auto& [k, v] : r1_cost) c.push_back({{"task", json::parse(k)}, {"cost", num(v)}});
    return {{"schema", kCheckpointSchema}, {"fingerprint", fingerprint}, {"iteration", iteration},
            {"theta", vec_json(theta)},    {"step_state", step.to_json()}, {"rng", r.str()},
            {"warm_starts", p},            {"r1_costs", c},                 {"r1_warm_starts", p1},
            {"history", history},          {"converged", converged},
            {"validation", validation},    {"validation_reference", validation_reference}};
  }
  static State from_json(const json& j) {
    State s;
    s.iteration = j.at("iteration").get<int>();
    s.theta = json_vec(j.at("theta"));
    s.step = modelopt::StepState::from_json(j.at("step_state"));
    std::istringstream r(j.at("rng").get<std::string>());
    r >> s.rng;
    for (const auto& w : j.at("warm_starts")) s.pool.push_back(WarmStart::from_json(w, "checkpoint/warm_starts"));
    if (j.contains("r1_warm_starts"))
      for (const auto& w : j.at("r1_warm_starts")) s.r1_pool.push_back(WarmStart::from_json(w, "checkpoint/r1_warm_starts"));
    for (const auto& c : j.at("r1_costs"))
      s.r1_cost[c.at("task").dump()] = c.at("cost").is_null() ? kNaN : c.at("cost").get<double>();
    s.history = j.at("history");
    s.converged = j.value("converged", false);
    s.validation = j.value("validation", json::array());
    s.validation_reference = j.value("validation_reference", json::array());
    return s;
  }
};

/// What must match for a resumed run to continue this one (everything but the iteration
/// budget, the stopping tolerance, plotting and the ROM snapshots).
json fingerprint(const experiment::Experiment& exp, const rom::Rom* initial_rom) {
  json s = exp.settings;
  for (const char* k : {"iterations", "gradient_tolerance", "plot", "rom_every", "gait_library", "viewer"}) s.erase(k);
  json fp = {{"robot", exp.raw.value("robot", json())}, {"solver", exp.raw.value("solver", json())}, {"settings", s}};
  if (!s.value("closed_loop_validation", json::object()).empty())
    for (const char* k : {"simulator", "controller"}) fp[k] = exp.raw.value(k, json());
  if (initial_rom) fp["initial_rom"] = initial_rom->to_json();
  return fp;
}

/// roms/ file name of the snapshot after `iterations` iterations (zero-padded: sorts in order).
std::string snapshot_name(int iterations) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "rom_%04d.json", iterations);
  return buf;
}

double task_distance(const Task& a, const Task& b) {
  double d = 0;
  for (int i = 0; i < Task::kNumParameters; ++i) {
    const double x = a.parameter(i), y = b.parameter(i);
    if (std::isnan(x) || std::isnan(y)) continue;
    d += (x - y) * (x - y);
  }
  return d;
}

/// The nearest solution of `pool` with `n` variables (the first of equally near ones), or null.
const WarmStart* nearest(const std::vector<WarmStart>& pool, const Task& t, long n) {
  const WarmStart* best = nullptr;
  double best_d = 0;
  for (const auto& w : pool) {
    if (w.x.size() != n) continue;
    const double d = task_distance(w.task, t);
    if (!best || d < best_d) {
      best = &w;
      best_d = d;
    }
  }
  return best;
}

json start_json(const WarmStart* w) { return w ? w->to_json() : json(nullptr); }

/// One inner job of an iteration (run by the executor, in any worker): the sample's full-model
/// (R1) solve unless its cost is cached, its ROM solve and its envelope gradient. A pure function
/// of `in` and of what the study fixed for the iteration (robot, solver, options, the ROM).
///   in:  {sample, task, r1: {cached: true, cost} | {cached: false, start: WarmStart | null},
///         start: WarmStart | null}
///   out: {r1: {solved, cost, solution?}?, r1_cost, solved, status, cost, gradient,
///         solution, solve_seconds (= r1_seconds + rom_seconds), gradient_seconds, retried_from_nominal_gait?,
///         retried_without_hessian? (a solve of the job needed solve_walking's first-order retry)}
json inner_job(const json& in, const std::shared_ptr<const robot::Robot>& robot, optim::NlpSolver& solver,
               const WalkingOptions& options, const std::shared_ptr<const rom::Rom>& rom, bool shift) {
  const Task t = Task::from_json(in.at("task"), "job");
  json out = json::object();
  double solve_seconds = 0, r1_seconds = 0;
  bool without_hessian = false;  // a solve needed the first-order retry
  double r1 = kNaN;
  WalkingProblem problem(robot, t, options, rom);
  // The task's nominal configurations: what the warm starts below are moved to, and kept with the
  // solutions for the tasks after (the same for R1 and the ROM: the nominal gait ignores the ROM).
  NominalGait nominal(problem);  // the ROM solve's cold start (one IK for both uses)
  const Eigen::VectorXd nominal_q = shift ? nominal.configurations() : Eigen::VectorXd();
  const json& r1_in = in.at("r1");
  if (r1_in.at("cached").get<bool>()) {
    r1 = r1_in.at("cost").is_null() ? kNaN : r1_in.at("cost").get<double>();
  } else {
    WalkingProblem full(robot, t, options);
    WalkingSolution s1;
    bool warm = false;
    if (!r1_in.at("start").is_null()) {  // from the nearest R1 solution of an earlier iteration
      s1 = solve_walking(full, solver, WarmStart::from_json(r1_in.at("start"), "job/r1/start").start_for(full, nominal_q));
      solve_seconds += s1.solve_seconds;
      without_hessian |= s1.first_order_retry;
      warm = true;
    }
    if (!warm || !s1.solved) {  // from the nominal gait (also when the warm start failed)
      s1 = solve_walking(full, solver, optim::NlpStart(nominal_gait(full)));
      solve_seconds += s1.solve_seconds;
      without_hessian |= s1.first_order_retry;
    }
    const bool ok = s1.solved && s1.cost > 0;
    r1 = ok ? s1.cost : kNaN;
    r1_seconds = solve_seconds;
    json r = {{"solved", ok}, {"cost", num(r1)}};
    if (ok) r["solution"] = WarmStart::of(t, s1.result, nominal_q).to_json();
    out["r1"] = r;
  }
  out["r1_cost"] = num(r1);
  const bool warm = !in.at("start").is_null();
  WalkingSolution sol = solve_walking(problem, solver,
                                      warm ? WarmStart::from_json(in.at("start"), "job/start").start_for(problem, nominal_q)
                                           : optim::NlpStart(nominal.x()));
  solve_seconds += sol.solve_seconds;
  without_hessian |= sol.first_order_retry;
  if (warm && !sol.solved) {  // a failed warm start: again from the nominal gait, as for R1
    sol = solve_walking(problem, solver, optim::NlpStart(nominal.x()));
    solve_seconds += sol.solve_seconds;
    without_hessian |= sol.first_order_retry;
    out["retried_from_nominal_gait"] = true;
  }
  if (without_hessian) out["retried_without_hessian"] = true;
  out["solved"] = sol.solved;
  out["status"] = optim::to_string(sol.result.status);
  out["cost"] = sol.solved ? json(sol.cost) : json(nullptr);
  double grad_seconds = 0;
  if (sol.solved && !std::isnan(r1)) {
    const auto g0 = std::chrono::steady_clock::now();
    const Eigen::VectorXd g = modelopt::envelope_gradient(problem, sol) / r1;
    grad_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
    out["gradient"] = vec_json(g);
    out["solution"] = WarmStart::of(t, sol.result, nominal_q).to_json();
  }
  out["solve_seconds"] = solve_seconds;
  out["r1_seconds"] = r1_seconds;
  out["rom_seconds"] = solve_seconds - r1_seconds;
  out["gradient_seconds"] = grad_seconds;
  return out;
}


std::string csv_number(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream o;
  o << std::setprecision(10) << v;
  return o.str();
}

std::string history_csv(const json& history, int samples) {
  std::ostringstream o;
  o << "iteration,mean_normalized_cost,gradient_norm,step_norm,step_length,h,failures,rejected";
  for (int i = 0; i < samples; ++i) o << ",cost_" << i;
  o << "\n";
  for (const auto& r : history) {
    o << r["iteration"].get<int>() << "," << csv_number(r["mean_normalized_cost"].is_null() ? kNaN : r["mean_normalized_cost"].get<double>())
      << "," << csv_number(r["gradient_norm"].get<double>()) << "," << csv_number(r["step_norm"].get<double>()) << ","
      << csv_number(r["step_length"].get<double>()) << "," << csv_number(r["h"].get<double>()) << ","
      << r["failures"].size() << "," << (r.value("rejected", false) ? 1 : 0);
    for (const auto& c : r["normalized_costs"]) o << "," << (c.is_null() ? "" : csv_number(c.get<double>()));
    o << "\n";
  }
  return o.str();
}

/// A {"grid": {axes}, "task": {...}} setting (as in the gait_library study) at JSON pointer `at`.
GaitGrid read_gait_library_setting(const json& gl, const std::string& at) {
  for (auto it = gl.begin(); it != gl.end(); ++it)
    if (it.key() != "grid" && it.key() != "task") throw InputError(at + "/" + it.key(), "unknown (known: grid, task)");
  return read_gait_grid(gl.value("grid", json()), gl.value("task", json::object()), at);
}

/// Model optimization's closed-loop validation (settings.closed_loop_validation): every `every`
/// iterations, and after the last, the current ROM gets its own gait library on `grid` and walks
/// the held-out `tasks` in the simulator under the experiment's controller (C2, through the
/// executor). A task's score is its closed-loop cost over the first cost any validated ROM
/// reached on it (iteration 0's, unless the initial ROM did not walk it); a task not walked
/// scores `fall_penalty`. The ROM with the lowest mean score is kept as rom_closed_loop_best.json.
/// The cost is C2's torque cost per second, or per metre walked (`per_metre`: a ROM that falls
/// short of the commanded speed does not look cheaper for it).
struct ClosedLoopValidation {
  int every = 10;
  std::vector<Task> tasks;
  GaitGrid grid;
  ClosedLoopSettings cl;
  double fall_penalty = 2.0;
  bool per_metre = false;

  static std::optional<ClosedLoopValidation> parse(const experiment::Experiment& exp, const std::string& at) {
    const json& j = exp.settings["closed_loop_validation"];
    if (j.empty()) return std::nullopt;
    ClosedLoopValidation v;
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string k = it.key();
      if (k != "every" && k != "tasks" && k != "gait_library" && k != "closed_loop" && k != "fall_penalty" && k != "cost")
        throw InputError(at + "/" + k, "unknown (known: every, tasks, gait_library, closed_loop, fall_penalty, cost)");
    }
    if (!j.contains("every") || !j["every"].is_number_integer() || j["every"].get<long long>() < 1 ||
        j["every"].get<long long>() > 100000)
      throw InputError(at + "/every", "give the iterations between validations, an integer in [1, 100000]");
    v.every = j["every"].get<int>();
    if (!j.contains("tasks") || !j["tasks"].is_array() || j["tasks"].empty())
      throw InputError(at + "/tasks", "give the held-out closed-loop tasks, a non-empty array of tasks");
    for (size_t i = 0; i < j["tasks"].size(); ++i)
      v.tasks.push_back(Task::from_json(j["tasks"][i], at + "/tasks/" + std::to_string(i)));
    const json gl = j.value("gait_library", json());
    if (!gl.is_object() || !gl.contains("grid"))
      throw InputError(at + "/gait_library", "give {\"grid\": {axes}, \"task\": {...}}: the validated ROMs' gait library "
                                             "(the controller's regularization) as in the gait_library study");
    v.grid = read_gait_library_setting(gl, at + "/gait_library");
    v.cl = parse_closed_loop(j.value("closed_loop", json::object()), at + "/closed_loop");
    if (j.contains("fall_penalty")) {
      const json& f = j["fall_penalty"];
      if (!f.is_number() || !(f.get<double>() >= 1) || !(f.get<double>() <= 1e6))
        throw InputError(at + "/fall_penalty", "must be a number in [1, 1e6] (the score of a task not walked)");
      v.fall_penalty = f.get<double>();
    }
    if (j.contains("cost")) {
      if (j["cost"] != "per_second" && j["cost"] != "per_metre")
        throw InputError(at + "/cost", "must be \"per_second\" (C2's torque cost per second) or \"per_metre\"");
      v.per_metre = j["cost"] == "per_metre";
      if (v.per_metre)
        for (size_t i = 0; i < v.tasks.size(); ++i)
          if (!(v.tasks[i].stride_length > 0))
            throw InputError(at + "/tasks/" + std::to_string(i) + "/stride_length",
                             "\"per_metre\" needs every task to walk forward (stride_length > 0)");
    }
    if (!exp.has("simulator"))
      throw InputError(exp.file + ":/simulator", "closed_loop_validation needs a simulator section (e.g. mujoco)");
    if (!exp.has("controller"))
      throw InputError(exp.file + ":/controller", "closed_loop_validation needs a controller section (rom_mpc)");
    if (!exp.section("controller").options.contains("rom"))
      throw InputError(exp.file + ":/controller", "the controller has no \"rom\" option (use rom_mpc)");
    return v;
  }

  /// Validates `rom` after `iteration` iterations and returns its record; `reference` holds the
  /// tasks' first costs (set here where still null). The root writes the ROM with its library to
  /// `dir`/rom_<iteration>.json; the runs go to `dir`/it<iteration>_task<i> (kept if keep_runs).
  json run(int iteration, const rom::Rom& rom, const experiment::Experiment& exp,
           const std::shared_ptr<const robot::Robot>& robot, const WalkingOptions& options, optim::NlpSolver& solver,
           exec::Executor& executor, const std::string& dir, json& reference) const {
    const auto t0 = std::chrono::steady_clock::now();
    json rec = {{"iteration", iteration}};
    json solves = json::array();
    auto lib = build_gait_library(robot, std::make_shared<const rom::Rom>(rom), options, solver, grid, true, solves);
    int lib_failed = 0;
    for (const auto& r : solves) lib_failed += !r["solved"].get<bool>();
    rec["gait_library_failed"] = lib_failed;
    rec["gait_library_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (reference.size() != tasks.size()) reference = json(std::vector<json>(tasks.size(), json(nullptr)));
    if (!lib) {  // the controller cannot run this ROM: every task counts as not walked
      rec["score"] = fall_penalty;
      rec["walked"] = 0;
      rec["runs"] = json::array();
      rec["reason"] = "its gait library: " + std::to_string(lib_failed) + " of " + std::to_string(solves.size()) +
                      " tasks not solved";
      return rec;
    }
    rom::Rom carried = rom;
    carried.origin = rom.origin + " after " + std::to_string(iteration) + " iterations";
    lib->info["closed_loop_validation"] = true;
    carried.metadata["gait_library"] = lib->to_json();
    const json rom_json = carried.to_json();
    const std::string name = snapshot_name(iteration);
    if (executor.is_root()) {
      fs::create_directories(dir);
      io::write_json_atomic(dir + "/" + name, rom_json);
    }
    std::vector<json> inputs;
    for (size_t i = 0; i < tasks.size(); ++i) {
      const std::string rel = "it" + std::to_string(iteration) + "_task" + std::to_string(i);
      const std::string what = "model_optimization: closed-loop validation of the ROM after " +
                               std::to_string(iteration) + " iterations at " + tasks[i].to_json().dump();
      inputs.push_back({{"experiment", closed_loop_experiment(exp, cl, json::object(), tasks[i], what)},
                        {"name", exp.file + " (closed_loop_validation " + rel + ")"},
                        {"dir", dir + "/" + rel},
                        {"rel_dir", rel},
                        {"controller_rom", rom_json}});
    }
    const bool keep = cl.keep_runs;
    const auto results = executor.map(inputs, [keep](const json& in) { return closed_loop_job(in, keep); });
    json runs = json::array();
    double sum = 0;
    int walked = 0;
    for (size_t i = 0; i < tasks.size(); ++i) {
      json r = results[i].ok ? results[i].output
                             : json{{"status", "failed"}, {"reason", "the job failed: " + results[i].error}, {"cost", nullptr}};
      r.erase("commands");
      double score = fall_penalty;
      if (r.at("status") == "ok" && per_metre) {  // per metre at the measured speed (none: not walked)
        if (r.at("cost_per_metre").is_number()) {
          r["cost"] = r.at("cost_per_metre");
        } else {
          r["status"] = "failed";
          r["reason"] = "did not walk forward";
          r["cost"] = nullptr;
        }
      }
      if (r.at("status") == "ok") {
        ++walked;
        if (reference[i].is_null()) reference[i] = r.at("cost");
        score = r.at("cost").get<double>() / reference[i].get<double>();
      }
      r["score"] = score;
      sum += score;
      runs.push_back(r);
    }
    rec["runs"] = runs;
    rec["walked"] = walked;
    rec["score"] = sum / static_cast<double>(tasks.size());
    rec["rom"] = name;
    rec["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rec;
  }
};

/// The validation record with the lowest score (the earliest of equal ones) that has a ROM file, or null.
const json* best_validation(const json& validation) {
  const json* best = nullptr;
  for (const auto& r : validation)
    if (r.contains("rom") && (!best || r["score"].get<double>() < (*best)["score"].get<double>())) best = &r;
  return best;
}

std::string validation_csv(const json& validation, size_t tasks) {
  std::ostringstream o;
  o << "iteration,score,walked";
  for (size_t i = 0; i < tasks; ++i) o << ",cost_" << i << ",score_" << i;
  o << "\n";
  for (const auto& r : validation) {
    o << r["iteration"].get<int>() << "," << csv_number(r["score"].get<double>()) << "," << r["walked"].get<int>();
    for (size_t i = 0; i < tasks; ++i) {
      const json c = i < r["runs"].size() ? r["runs"][i].value("cost", json()) : json();
      const json sc = i < r["runs"].size() ? r["runs"][i].value("score", json()) : json();
      o << "," << (c.is_number() ? csv_number(c.get<double>()) : "") << ","
        << (sc.is_number() ? csv_number(sc.get<double>()) : "");
    }
    o << "\n";
  }
  return o.str();
}
/// The settings as the run uses them: read and checked before anything is solved.
struct ModelOptimizationInput {
  std::shared_ptr<const robot::Robot> robot;
  std::shared_ptr<optim::NlpSolver> solver;
  WalkingOptions options;
  TaskDistribution dist;
  int samples = 0, iterations = 0, r1_warm_starts = 0, rom_every = 0;
  double gtol = 0;
  bool shift = true;
  modelopt::StepRule rule;
  std::optional<GaitGrid> gait_grid;
  rom::Rom rom;  ///< iteration 0
  std::optional<Task> viewer_task;
  std::optional<ClosedLoopValidation> validation;
};

ModelOptimizationInput read_model_optimization(const experiment::Experiment& exp, const rom::Rom* initial_rom) {
  const std::string at = exp.file + ":/settings";
  std::shared_ptr<const robot::Robot> robot = exp.create<robot::Robot>("robot");
  auto solver = exp.create<optim::NlpSolver>("solver");
  WalkingOptions options = WalkingOptions::defaults_for(*robot);
  options.apply_json(exp.settings["trajopt"], *robot, at + "/trajopt");
  const TaskDistribution dist = TaskDistribution::from_json(exp.settings["tasks"], at + "/tasks", Task{});
  const int samples = exp.settings["samples"].get<int>();
  const int iterations = exp.settings["iterations"].get<int>();
  const double gtol = exp.settings["gradient_tolerance"].get<double>();
  const int r1_warm_starts = exp.settings["r1_warm_starts"].get<int>();
  const int rom_every = exp.settings["rom_every"].get<int>();
  const bool shift = exp.settings["warm_start_shift"].get<bool>();
  if (samples % dist.strata() != 0)
    throw InputError(at + "/samples", "must be a multiple of the tasks' " + std::to_string(dist.strata()) +
                                          " strata (the product of the \"cells\" given), so that every iteration "
                                          "draws the same number of samples from each");
  const modelopt::StepRule rule = modelopt::StepRule::from_json(exp.settings["step"], at + "/step");
  std::optional<GaitGrid> gait_grid;  // read now: bad input is refused before any work
  if (const json& gl = exp.settings["gait_library"]; !gl.empty())
    gait_grid = read_gait_library_setting(gl, at + "/gait_library");
  rom::Rom rom = initial_rom ? *initial_rom : lip_rom(*robot, LipRomConfig::from_json(exp.settings["lip"], at + "/lip"));
  rom.origin = "model_optimization of " + exp.file;
  // the problem's own checks (the robot, the options, the ROM's inputs) do not depend on the task
  WalkingProblem check(robot, dist.center(), options, std::make_shared<const rom::Rom>(rom));
  std::optional<Task> viewer_task;
  if (const json& v = exp.settings["viewer"]; !v.empty()) {
    for (auto it = v.begin(); it != v.end(); ++it)
      if (it.key() != "task") throw InputError(at + "/viewer/" + it.key(), "unknown (known: task)");
    viewer_task = Task::from_json(v.value("task", json::object()), at + "/viewer/task");
  }
  std::optional<ClosedLoopValidation> validation = ClosedLoopValidation::parse(exp, at + "/closed_loop_validation");
  return {robot, solver, options, dist, samples, iterations, r1_warm_starts, rom_every, gtol, shift, rule,
          gait_grid, rom, viewer_task, validation};
}

}  // namespace

const plugin::OptionSpecs& model_optimization_settings() {
  using plugin::OptionType;
  static const plugin::OptionSpecs specs = {
      {"tasks", OptionType::kObject, json::object(),
       "task distribution: per parameter (stride_length, pelvis_height, ground_incline, turning_rate, duration) "
       "a value, {\"uniform\": [lo, hi]}, {\"uniform\": [lo, hi], \"cells\": k} (stratified) or {\"grid\": [...]}"},
      {"samples", OptionType::kInt, 8, "tasks sampled per iteration (N; with cells, a multiple of their product)",
       plugin::at_least(1)},
      {"iterations", OptionType::kInt, 300, "iteration budget (counting the ones of a resumed run)",
       plugin::at_least(0)},
      {"seed", OptionType::kInt, 0, "seed of the task sampling"},
      {"gradient_tolerance", OptionType::kNumber, 0.0, "stop when the mean gradient's norm is below this (0: never)"},
      {"step", OptionType::kObject, json::object(),
       "step rule {\"h\": 1e-3, \"momentum\": 0.8, \"normalize\": true, \"shrink\": 0.5, \"on_rise\": \"shrink\" or "
       "\"backtrack\", \"max_backtracks\": 3} (plain: momentum 0, normalize false, shrink 1)"},
      {"lip", OptionType::kObject, json::object(),
       "bases of the initial LIP ROM: {\"embedding_order\": 2, \"dynamics_order\": 2, \"trainable\": \"both\"}"},
      {"trajopt", OptionType::kObject, json::object(), "transcription and cost options (docs/trajopt.md)"},
      {"plot", OptionType::kBool, true, "draw the cost-vs-iteration figure"},
      {"r1_warm_starts", OptionType::kInt, 16,
       "full-model (R1) solutions kept to warm-start the R1 solve of a new task from the nearest one (0: always "
       "from the nominal gait)",
       plugin::at_least(0)},
      {"rom_every", OptionType::kInt, 0,
       "also save the ROM every this many iterations, as roms/rom_<iterations done>.json (0: only rom.json)",
       plugin::at_least(0)},
      {"gait_library", OptionType::kObject, json::object(),
       "at the end, the trained ROM's gait library for the walking controller: {\"grid\": {axes}, \"task\": {...}} as "
       "in the gait_library study ({}: none); rom.json then carries it"},
      {"warm_start_shift", OptionType::kBool, true,
       "move a warm start's knot configurations by the nominal gait's change between the two tasks "
       "(docs/trajopt.md)"},
      {"viewer", OptionType::kObject, json::object(),
       "at the end, viewer.html: one stride of {\"task\": {...}} solved with the initial ROM and with the "
       "optimized one ({}: no viewer; docs/viewer.md)"},
      {"closed_loop_validation", OptionType::kObject, json::object(),
       "held-out closed-loop tasks: {\"every\": k, \"tasks\": [task...], \"gait_library\": {\"grid\": {axes}, "
       "\"task\": {...}}, \"closed_loop\": {as in evaluate}, \"fall_penalty\": 2, \"cost\": \"per_second\" or "
       "\"per_metre\"}: every k iterations and after the "
       "last, the ROM walks them in the simulator section under the controller section; the best is kept as "
       "rom_closed_loop_best.json ({}: none; docs/modelopt.md)"},
  };
  return specs;
}

void check_model_optimization(const experiment::Experiment& exp, const rom::Rom* initial_rom) {
  const ModelOptimizationInput in = read_model_optimization(exp, initial_rom);
  if (!in.validation) return;
  // every validation run's simulate experiment as its job reads it (with the controller's own
  // "rom"; each validated ROM replaces it)
  std::vector<experiment::Experiment> runs;
  for (size_t i = 0; i < in.validation->tasks.size(); ++i)
    runs.push_back(study::parse_experiment(
        closed_loop_experiment(exp, in.validation->cl, json::object(), in.validation->tasks[i], "check").dump(),
        exp.file + " (closed_loop_validation task " + std::to_string(i) + ")"));
  check_simulate_runs(runs);
}

namespace {

/// The jobs' inputs of one iteration, one per sampled task: its R1 cost when cached, else the
/// nearest kept R1 solution as its start (r1_warm_starts > 0); the nearest solution of the last
/// iteration as the ROM solve's start.
std::vector<json> sample_inputs(const std::vector<Task>& tasks, const State& st,
                                const std::shared_ptr<const robot::Robot>& robot, const WalkingOptions& options,
                                const std::shared_ptr<const rom::Rom>& current, int r1_warm_starts) {
  std::vector<json> inputs;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const Task& t = tasks[i];
    json r1 = {{"cached", false}};
    if (auto c = st.r1_cost.find(t.to_json().dump()); c != st.r1_cost.end()) {
      r1 = {{"cached", true}, {"cost", num(c->second)}};
    } else {
      const long n_full = WalkingProblem(robot, t, options).num_variables();
      r1["start"] = start_json(r1_warm_starts > 0 ? nearest(st.r1_pool, t, n_full) : nullptr);
    }
    const long n_rom = WalkingProblem(robot, t, options, current).num_variables();
    inputs.push_back({{"sample", static_cast<int>(i)}, {"task", t.to_json()}, {"r1", r1}, {"start", start_json(nearest(st.pool, t, n_rom))}});
  }
  return inputs;
}

/// One iteration's samples, read from its jobs' results.
struct IterationSamples {
  Eigen::VectorXd grad_sum;      ///< Σ ∇J_i / J_i(R1) over the successful samples
  double cost_sum = 0;           ///< Σ J_i / J_i(R1) over them
  int ok = 0;                    ///< how many
  json costs = json::array(), raw = json::array(), failures = json::array();
  json sample_seconds, retried = json::array(), retried_first_order = json::array();
  double grad_seconds = 0, solve_seconds = 0, r1_seconds = 0, rom_seconds = 0;
  std::vector<WarmStart> pool;   ///< the successful samples' solutions (the next iteration's starts)
};

/// Reads the results in sample order: a failed job, an unsolved R1 or ROM solve is a recorded
/// failure (left out of the means, Algorithm 1); an R1 solved in a job goes into st's cache and
/// (r1_warm_starts > 0) its pool of the last r1_warm_starts solutions.
IterationSamples collect_samples(const std::vector<Task>& tasks, const std::vector<exec::JobResult>& results,
                                 int n_theta, int r1_warm_starts, State& st) {
  const int samples = static_cast<int>(tasks.size());
  IterationSamples it;
  it.grad_sum = Eigen::VectorXd::Zero(n_theta);
  // each job's solve time (R1 when solved in it, and the ROM's): the critical path of an
  // iteration on many ranks is its slowest sample (scripts/scaling_estimate.py)
  it.sample_seconds = json(std::vector<std::nullptr_t>(static_cast<std::size_t>(samples), nullptr));
  for (int i = 0; i < samples; ++i) {
    const Task& t = tasks[i];
    const exec::JobResult& res = results[i];
    if (!res.ok) {
      it.failures.push_back({{"sample", i}, {"task", t.to_json()}, {"reason", "the job failed: " + res.error}});
      it.raw.push_back(nullptr);
      it.costs.push_back(nullptr);
      continue;
    }
    const json& o = res.output;
    it.sample_seconds[i] = o.at("solve_seconds");
    if (o.value("retried_from_nominal_gait", false)) it.retried.push_back(i);
    if (o.value("retried_without_hessian", false)) it.retried_first_order.push_back(i);
    it.solve_seconds += o.at("solve_seconds").get<double>();
    it.grad_seconds += o.at("gradient_seconds").get<double>();
    it.r1_seconds += o.value("r1_seconds", 0.0);
    it.rom_seconds += o.value("rom_seconds", 0.0);
    if (o.contains("r1")) {  // solved in this job: cache it (in sample order)
      const json& r1 = o.at("r1");
      st.r1_cost.emplace(t.to_json().dump(), r1.at("cost").is_null() ? kNaN : r1.at("cost").get<double>());
      if (r1.contains("solution") && r1_warm_starts > 0) {
        st.r1_pool.push_back(WarmStart::from_json(r1.at("solution"), "job/r1/solution"));
        if (st.r1_pool.size() > static_cast<std::size_t>(r1_warm_starts)) st.r1_pool.erase(st.r1_pool.begin());
      }
    }
    const double r1 = o.at("r1_cost").is_null() ? kNaN : o.at("r1_cost").get<double>();
    it.raw.push_back(o.at("cost"));
    if (!o.at("solved").get<bool>() || std::isnan(r1)) {
      const std::string why =
          std::isnan(r1) ? "the full model (R1) did not solve" : "ROM solve: " + o.at("status").get<std::string>();
      it.failures.push_back({{"sample", i}, {"task", t.to_json()}, {"reason", why}});
      it.costs.push_back(nullptr);
      continue;
    }
    it.grad_sum += json_vec(o.at("gradient"));
    const double c = o.at("cost").get<double>() / r1;
    it.cost_sum += c;
    it.costs.push_back(c);
    it.pool.push_back(WarmStart::from_json(o.at("solution"), "job/solution"));
    ++it.ok;
  }
  return it;
}

/// Iteration k's entry of the history (result.json, checkpoint.json, iterations.csv).
json iteration_record(int k, double mean, const IterationSamples& got, const json& tasks, const Eigen::VectorXd& g,
                      const modelopt::Step& step, double wall_seconds) {
  return {{"iteration", k},
          {"mean_normalized_cost", mean},
          {"normalized_costs", got.costs},
          {"costs", got.raw},
          {"tasks", tasks},
          {"gradient_norm", g.norm()},
          {"step_norm", step.delta.norm()},
          {"step_length", step.alpha},
          {"h", step.h},
          {"shrunk", step.shrunk},
          {"rejected", step.rejected},
          {"failures", got.failures},
          {"retried_from_nominal_gait", got.retried},
          {"retried_without_hessian", got.retried_first_order},
          {"solve_seconds", got.solve_seconds},
          {"r1_seconds", got.r1_seconds},
          {"rom_seconds", got.rom_seconds},
          {"sample_seconds", got.sample_seconds},
          {"gradient_seconds", got.grad_seconds},
          {"wall_seconds", wall_seconds}};
}

/// A resumed run's state: the checkpoint of the most iterations of the two places one can be (the
/// finished result's, or the live one beside a killed run's folder), refused unless made with the
/// same settings, robot and solver (`fp`); θ into `rom`; the earlier ROM snapshots and closed-loop
/// validations copied into the result and beside the live checkpoint.
void resume(const std::string& resume_dir, const json& fp, bool root, bool quiet, io::ResultDir& out,
            const std::string& live_dir, rom::Rom& rom, State& st) {
  std::vector<std::string> candidates = {resume_dir + "/checkpoint.json",
                                         fs::absolute(resume_dir).string() + ".checkpoint/checkpoint.json"};
  json best;
  for (const auto& c : candidates)
    if (fs::exists(c)) {
      json j = io::read_json_file(c);
      if (j.value("schema", "") != kCheckpointSchema) throw InputError(c, "not a model_optimization checkpoint");
      if (best.is_null() || j["iteration"].get<int>() > best["iteration"].get<int>()) best = j;
    }
  if (best.is_null()) throw InputError("--resume " + resume_dir, "no checkpoint.json there (nor " + candidates[1] + ")");
  if (!fingerprints_match(best["fingerprint"], fp, model_optimization_settings()))
    throw InputError("--resume " + resume_dir,
                     "the checkpoint was made with other settings, robot or solver (only iterations, "
                     "gradient_tolerance, plot, rom_every and gait_library may change); was: " + best["fingerprint"].dump());
  st = State::from_json(best);
  if (st.theta.size() != rom.n_theta())
    throw InputError("--resume " + resume_dir, "the checkpoint's θ has another size than the ROM's");
  rom.set_theta(st.theta);
  if (!quiet) std::cerr << "model_optimization: resuming at iteration " << st.iteration << "\n";
  if (!root) return;
  for (const char* sub : {"roms", kValidationDir})
    for (const std::string& d : {resume_dir + "/" + sub, fs::absolute(resume_dir).string() + ".checkpoint/" + sub}) {
      std::error_code ec;
      if (!fs::is_directory(d, ec)) continue;
      for (const auto& f : fs::directory_iterator(d)) {
        const std::string name = f.path().filename().string();
        for (const std::string& to : {out.path(sub), live_dir + "/" + sub}) {
          fs::create_directories(to);
          if (!fs::exists(to + "/" + name)) fs::copy(f.path(), to + "/" + name, fs::copy_options::recursive);
        }
      }
    }
}

/// The trained ROM's own gaits (settings gait_library), carried by rom.json: false when a task
/// was not solved (gait_library_run.json says which; rom.json then carries none).
bool write_gait_library(const experiment::Experiment& exp, const ModelOptimizationInput& in, const rom::Rom& rom,
                        int iterations_done, bool quiet, io::ResultDir& out) {
  json solves = json::array();
  auto lib = build_gait_library(in.robot, std::make_shared<const rom::Rom>(rom), in.options, *in.solver, *in.gait_grid,
                                quiet, solves);
  out.write_json("gait_library_run.json", {{"schema", "romopt.gait_library_run/1"}, {"solves", solves}});
  if (!lib) {
    std::cerr << "model_optimization: a gait-library task was not solved (gait_library_run.json); rom.json "
                 "carries no library\n";
    return false;
  }
  lib->info["experiment"] = exp.file;
  lib->info["iterations"] = iterations_done;
  rom::Rom carried = rom;
  carried.metadata["gait_library"] = lib->to_json();
  out.write_json("gait_library.json", carried.metadata["gait_library"]);
  carried.save(out.path("rom.json"));
  return true;
}

/// viewer.html: one stride of `task` with the initial ROM and with the optimized one.
void write_viewer_strides(const ModelOptimizationInput& in, const Task& task, bool given_initial_rom,
                          const std::shared_ptr<const rom::Rom>& start_rom, const rom::Rom& rom, int iterations_done,
                          io::ResultDir& out) {
  viewer::Scene scene;
  scene.title = "model_optimization " + in.robot->spec().name + ": initial against optimized ROM, task " +
                task.to_json().dump();
  const std::string first = given_initial_rom ? "initial ROM" : "LIP (initial ROM)";
  const std::vector<std::pair<std::string, std::shared_ptr<const rom::Rom>>> models = {
      {first, start_rom},
      {"optimized ROM (" + std::to_string(iterations_done) + " iterations)", std::make_shared<const rom::Rom>(rom)}};
  for (const auto& [name, r] : models) {
    WalkingProblem problem(in.robot, task, in.options, r);
    NominalGait nominal(problem);
    const WalkingSolution sol = solve_walking(problem, *in.solver, optim::NlpStart(nominal.x()));
    if (!sol.solved) {
      std::cerr << "model_optimization: the viewer's stride with the " << name << " did not solve ("
                << optim::to_string(sol.result.status) << "); the page leaves it out\n";
      continue;
    }
    viewer::Motion m = viewer::stride_motion(problem, sol.result.x, name);
    m.info = {{"cost", sol.cost}};
    scene.terrain = viewer::stride_terrain(problem);
    scene.motions.push_back(std::move(m));
  }
  if (!scene.motions.empty()) viewer::write_viewer(out.path("viewer.html"), *in.robot, scene);
}

/// The validated ROMs (and kept runs) from beside the live checkpoint into the result, and the
/// best of them as rom_closed_loop_best.json.
void collect_validations(const std::string& live_dir, const json& history, io::ResultDir& out) {
  fs::copy(live_dir + "/" + kValidationDir, out.path(kValidationDir),
           fs::copy_options::recursive | fs::copy_options::update_existing);
  if (const auto three = viewer::three_js()) io::write_file_atomic(out.path(std::string(kValidationDir) + "/three.min.js"), *three);
  if (const json* best = best_validation(history))
    fs::copy_file(out.path(std::string(kValidationDir) + "/" + (*best)["rom"].get<std::string>()),
                  out.path("rom_closed_loop_best.json"), fs::copy_options::overwrite_existing);
}

}  // namespace

int run_model_optimization(const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx,
                           const rom::Rom* initial_rom) {
    const std::string at = exp.file + ":/settings";
    // The executor first: under mpirun it initializes MPI. Every rank runs this whole function
    // with the same state; only the root writes files and prints.
    const std::shared_ptr<exec::Executor> executor = ctx.executor ? ctx.executor : create_executor(exp);
    const bool root = executor->is_root();
    const bool quiet = ctx.quiet || !root;
    ModelOptimizationInput in = read_model_optimization(exp, initial_rom);
    const std::shared_ptr<const robot::Robot> robot = in.robot;
    const auto solver = in.solver;
    const WalkingOptions& options = in.options;
    const TaskDistribution& dist = in.dist;
    const int samples = in.samples, iterations = in.iterations, r1_warm_starts = in.r1_warm_starts;
    const int rom_every = in.rom_every;
    const double gtol = in.gtol;
    const bool shift = in.shift;
    const modelopt::StepRule& rule = in.rule;
    const std::optional<GaitGrid>& gait_grid = in.gait_grid;
    rom::Rom& rom = in.rom;
    const std::optional<ClosedLoopValidation>& validation = in.validation;
    const auto start_rom = std::make_shared<const rom::Rom>(rom);  // for the viewer
    const std::optional<Task>& viewer_task = in.viewer_task;
    const json fp = fingerprint(exp, initial_rom);

    // The live checkpoint survives a killed run (the result folder appears only at the end).
    // A killed run leaves it beside the result: `--resume <out>.checkpoint --out <out>`.
    const std::string live_dir = fs::absolute(out.out()).string() + ".checkpoint";
    const std::string live = live_dir + "/checkpoint.json";
    State st;
    st.rng.seed(static_cast<std::uint64_t>(exp.settings["seed"].get<long long>()));
    st.theta = rom.theta();
    if (!ctx.resume_dir.empty()) resume(ctx.resume_dir, fp, root, quiet, out, live_dir, rom, st);

    const json executor_info = {{"plugin", exp.has("executor") ? exp.section("executor").plugin : kDefaultExecutor},
                                {"workers", executor->workers()}};
    auto validation_json = [&]() -> json {
      if (!validation) return nullptr;
      const json* best = best_validation(st.validation);
      json tasks = json::array();
      for (const auto& t : validation->tasks) tasks.push_back(t.to_json());
      return {{"every", validation->every},
              {"tasks", tasks},
              {"fall_penalty", validation->fall_penalty},
              {"cost", validation->per_metre ? "per_metre" : "per_second"},
              {"reference_costs", st.validation_reference},
              {"best_iteration", best ? json((*best)["iteration"]) : json(nullptr)},
              {"best_score", best ? json((*best)["score"]) : json(nullptr)},
              {"best_rom", best ? json(std::string(kValidationDir) + "/" + (*best)["rom"].get<std::string>()) : json(nullptr)},
              {"history", st.validation}};
    };
    // The closed-loop validation of the current ROM after st.iteration iterations (once per
    // iteration count: a resumed run does not repeat it).
    auto validate = [&]() {
      if (!validation) return;
      for (const auto& r : st.validation)
        if (r["iteration"].get<int>() == st.iteration) return;
      json rec = validation->run(st.iteration, rom, exp, robot, options, *solver, *executor,
                                 live_dir + "/" + kValidationDir, st.validation_reference);
      st.validation.push_back(rec);
      if (!quiet) {
        const json* best = best_validation(st.validation);
        std::ostringstream msg;
        msg << "closed-loop validation after " << st.iteration << " iterations: walked " << rec["walked"].get<int>()
            << " of " << validation->tasks.size() << ", score " << std::setprecision(4) << rec["score"].get<double>()
            << " (best: after " << (best ? (*best)["iteration"].get<int>() : -1) << " iterations), "
            << std::setprecision(3) << rec.value("wall_seconds", 0.0) << " s";
        std::cerr << "model_optimization: " << msg.str() << "\n";
      }
    };
    auto write_outputs = [&]() {
      if (!root) return;  // MPI ranks other than 0 write nothing
      if (rom_every > 0 && st.iteration > 0 && st.iteration % rom_every == 0) {
        // a snapshot, in the result and beside the live checkpoint (so a resumed run keeps it),
        // written before the checkpoint that counts its iteration
        const std::string name = snapshot_name(st.iteration);
        fs::create_directories(out.path("roms"));
        fs::create_directories(live_dir + "/roms");
        rom.save(out.path("roms/" + name));
        rom.save(live_dir + "/roms/" + name);
      }
      const json ck = st.to_json(fp);
      out.write_json("checkpoint.json", ck);
      fs::create_directories(live_dir);
      io::write_json_atomic(live, ck);
      out.write_text("iterations.csv", history_csv(st.history, samples));
      if (validation) out.write_text("closed_loop_validation.csv", validation_csv(st.validation, validation->tasks.size()));
      rom.save(out.path("rom.json"));
      json first = st.history.empty() ? json() : st.history.front()["mean_normalized_cost"];
      json last = st.history.empty() ? json() : st.history.back()["mean_normalized_cost"];
      out.write_json("result.json", {{"schema", "romopt.model_optimization/1"},
                                     {"robot", robot->spec().name},
                                     {"options", options.to_json()},
                                     {"tasks", dist.to_json()},
                                     {"samples", samples},
                                     {"executor", executor_info},
                                     {"step_rule", rule.to_json()},
                                     {"iterations_done", st.iteration},
                                     {"converged", st.converged},
                                     {"first_mean_normalized_cost", first},
                                     {"last_mean_normalized_cost", last},
                                     {"theta", vec_json(st.theta)},
                                     {"history", st.history},
                                     {"closed_loop_validation", validation_json()}});
    };

    io::Progress progress("model_optimization " + robot->spec().name, std::max(0, iterations - st.iteration), quiet);
    const int first_iteration = st.iteration;
    int total_failures = 0;
    while (st.iteration < iterations && !st.converged) {
      if (validation && st.iteration % validation->every == 0) {
        validate();
        write_outputs();
      }
      const int k = st.iteration;
      auto current = std::make_shared<const rom::Rom>(rom);
      std::vector<Task> tasks;
      for (int i = 0; i < samples; ++i) tasks.push_back(dist.sample(st.rng, i % dist.strata()));
      json task_json = json::array();
      for (const Task& t : tasks) task_json.push_back(t.to_json());
      // One map() over the N samples: the jobs' inputs fix everything they depend on (the
      // warm starts, the cached R1 costs), so the result does not depend on the executor.
      const std::vector<json> inputs = sample_inputs(tasks, st, robot, options, current, r1_warm_starts);
      const auto m0 = std::chrono::steady_clock::now();
      const std::vector<exec::JobResult> results = executor->map(
          inputs, [&robot, &solver, &options, current, shift](const json& in) {
            return inner_job(in, robot, *solver, options, current, shift);
          });
      const double map_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - m0).count();
      IterationSamples got = collect_samples(tasks, results, rom.n_theta(), r1_warm_starts, st);
      const json& failures = got.failures;
      const int ok = got.ok;
      total_failures += static_cast<int>(failures.size());
      if (ok == 0) {
        write_outputs();
        throw StudyError("iteration " + std::to_string(k) + ": no sample solved (" + failures.dump() + ")");
      }
      st.pool = std::move(got.pool);
      const Eigen::VectorXd g = got.grad_sum / ok;
      const double mean = got.cost_sum / ok;
      const modelopt::Step step = modelopt::take_step(rule, st.step, g, mean);
      st.theta += step.delta;
      rom.set_theta(st.theta);
      st.history.push_back(iteration_record(k, mean, got, task_json, g, step, map_seconds));
      st.iteration = k + 1;
      if (gtol > 0 && g.norm() < gtol) st.converged = true;
      write_outputs();
      std::ostringstream msg;
      msg << "iter " << k << ": cost " << std::setprecision(5) << mean << " | failures " << failures.size() << "/"
          << samples << " | |g| " << std::setprecision(3) << g.norm();
      if (step.rejected) msg << " | rejected: cost rose, back along the last step";
      progress.update(st.iteration - first_iteration, msg.str());
      progress.keep();  // one line per iteration: the cost curve as it falls
    }
    progress.finish();
    if (validation) validate();  // the final ROM (plain training's result) is always validated
    if (st.iteration == first_iteration || validation) write_outputs();  // nothing ran (e.g. resumed at the budget)
    if (!root) return 0;
    int exit_code = 0;
    if (gait_grid && !write_gait_library(exp, in, rom, st.iteration, quiet, out)) exit_code = kExitStudyFailed;
    if (viewer_task) write_viewer_strides(in, *viewer_task, initial_rom != nullptr, start_rom, rom, st.iteration, out);
    if (exp.settings["plot"].get<bool>() && !st.history.empty())
      io::run_plot("model_optimization.py", {out.path("iterations.csv"), out.path("model_optimization.png")});
    if (validation) collect_validations(live_dir, st.validation, out);
    std::error_code ec;
    fs::remove_all(live_dir, ec);  // the result folder (committed next) holds the checkpoint now
    (void)total_failures;  // failed samples are part of Algorithm 1 (left out, recorded): not an error
    return exit_code;
}

StudySpec model_optimization_study() {
  StudySpec s;
  s.name = "model_optimization";
  s.description = "Algorithm 1: optimize the ROM's parameters over a task distribution by the Envelope-Theorem gradient";
  s.sections = {{"robot", "robot", true, "the robot that walks"},
                {"solver", "nlp_solver", true, "the NLP solver of the inner trajectory optimizations (e.g. ipopt)"},
                {"executor", "executor", false,
                 "where the N inner solves of an iteration run: processes (default, one worker per core), mpi, serial"},
                {"simulator", "simulator", false, "the physics engine of closed_loop_validation"},
                {"controller", "controller", false, "the ROM controller of closed_loop_validation (rom_mpc; its \"rom\" is set)"}};
  s.settings = model_optimization_settings();
  s.check = [](const experiment::Experiment& exp) { check_model_optimization(exp); };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    return run_model_optimization(exp, out, ctx);
  };
  return s;
}

}  // namespace romopt::study
