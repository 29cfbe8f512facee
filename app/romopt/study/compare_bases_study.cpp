#include "romopt/study/compare_bases_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <utility>

#include "romopt/common/error.h"
#include "romopt/common/physical_range.h"
#include "romopt/control/lip_walk.h"
#include "romopt/control/rom_planner.h"
#include "romopt/exec/executor.h"
#include "romopt/io/json_file.h"
#include "romopt/io/json_values.h"
#include "romopt/io/plot.h"
#include "romopt/robot/robot.h"
#include "romopt/rom/rom.h"
#include "romopt/study/create_executor.h"
#include "romopt/study/model_optimization_study.h"
#include "romopt/trajopt/lip_rom.h"

namespace romopt::study {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One configuration: a name and the initial ROM of its model optimization.
struct Configuration {
  std::string name;
  json lip;  ///< the `lip` block (the base's, with the configuration's keys replacing it)
  std::string embedding_basis = "monomial", dynamics_basis = "monomial";
  rom::Rom rom;
};

/// The LIP of lip_rom() with the plugin of its extra features (embedding part 1: the monomials
/// of the other signals; dynamics part 1: the monomials of (y, ẏ)) replaced by `emb_plugin` /
/// `dyn_plugin` with the same options (input_size, order, indices, names), Θ still picking the
/// LIP terms, so the ROM is the LIP. Unknown plugins or options: InputError at `where_e/d`.
rom::Rom lip_rom_with_bases(const robot::Robot& robot, const trajopt::LipRomConfig& cfg, const std::string& emb_plugin,
                            const std::string& dyn_plugin, const std::string& where_e, const std::string& where_d) {
  rom::Rom lip = trajopt::lip_rom(robot, cfg);
  if (emb_plugin == "monomial" && dyn_plugin == "monomial") return lip;
  auto rebuild = [](const rom::BasisRef& ref, const std::string& plugin, const std::string& where, int& n0) {
    json parts = ref.options.at("parts");
    n0 = rom::make_basis(parts[0].at("plugin").get<std::string>(), parts[0].at("options"), where).basis->size();
    if (plugin != "monomial") {
      if (parts.size() < 2)
        throw InputError(where, "there are no extra features to put in a '" + plugin + "' basis (order 0)");
      // the part itself first, so that an unknown plugin or option names this configuration
      rom::make_basis(plugin, parts[1].at("options"), where);
      parts[1]["plugin"] = plugin;
    }
    return rom::make_basis("composite", {{"parts", parts}}, where);
  };
  int ne0 = 0, nd0 = 0;
  rom::BasisRef emb = rebuild(lip.embedding_basis(), emb_plugin, where_e, ne0);
  rom::BasisRef dyn = rebuild(lip.dynamics_basis(), dyn_plugin, where_d, nd0);
  rom::Rom r(lip.n_y(), lip.n_tau(), emb, dyn, lip.trainable());
  Eigen::MatrixXd Te = Eigen::MatrixXd::Zero(r.n_y(), r.n_phi_e());
  Te.leftCols(ne0) = lip.theta_e().leftCols(ne0);
  Eigen::MatrixXd Td = Eigen::MatrixXd::Zero(r.n_y(), r.n_phi_d());
  Td.leftCols(nd0) = lip.theta_d().leftCols(nd0);
  r.set_theta_e(Te);
  r.set_theta_d(Td);
  r.embedding_signals = lip.embedding_signals;
  r.robot = lip.robot;
  r.origin = lip.origin + "; extra embedding features: " + emb_plugin + ", extra dynamics features: " + dyn_plugin;
  return r;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const auto i = std::min(v.size() - 1, static_cast<std::size_t>(std::max(1.0, std::ceil(q * static_cast<double>(v.size())))) - 1);
  return v[i];
}

constexpr auto num = io::number_or_null;
double get(const json& j) { return j.is_number() ? j.get<double>() : kNaN; }
json costs_json(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream o;
  o << std::setprecision(8) << v;
  return o.str();
}

std::string csv_text(std::string s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c == '\n' ? ' ' : c;
  }
  return o + "\"";
}

/// The planner's solve times over a ROM-only closed-loop walk (re-planning every tick with `rom`;
/// the plant: `rom` itself, control::walk_rom, or the LIP, control::walk_lip), or
/// {"available": false, "reason"}.
json planner_times(const rom::Rom& rom, const json& ps, const std::string& at) {
  if (rom.n_y() != 3)
    return {{"available", false},
            {"reason", "n/a: the ROM planner takes 3D ROMs of the CoM relative to the stance foot; this ROM has n_y = " +
                           std::to_string(rom.n_y())}};
  control::RomPlannerOptions opt = control::RomPlannerOptions::from_json(ps["options"], at + "/options");
  std::unique_ptr<control::RomPlanner> planner;
  try {
    planner = std::make_unique<control::RomPlanner>(rom, opt);
  } catch (const InputError& e) {
    return {{"available", false}, {"reason", std::string("n/a: ") + e.what()}};
  }
  control::PlannerCommand cmd;
  cmd.vx = ps["vx"].get<double>();
  cmd.turning_rate = ps["turning_rate"].get<double>();
  control::LipWalkStart start;
  start.com.z() = ps["com_height"].get<double>();
  const double duration = ps["duration"].get<double>(), tick = ps["tick"].get<double>();
  const auto steps = ps["plant"] == "lip" ? control::walk_lip(*planner, cmd, duration, tick, start)
                                          : control::walk_rom(*planner, cmd, duration, tick, start);
  std::vector<double> solve, total;
  int failures = 0;
  double iters = 0;
  for (const auto& s : steps) {
    if (!s.result.ok()) ++failures;
    solve.push_back(s.result.solve_seconds);
    total.push_back(s.result.total_seconds);
    iters += s.result.iterations;
  }
  const double dist = steps.empty() ? 0.0 : (steps.back().com - start.com).head<2>().norm();
  return {{"available", true},
          {"plant", ps["plant"]},
          {"plans", steps.size()},
          {"failures", failures},
          {"solve_median_s", num(percentile(solve, 0.5))},
          {"solve_p99_s", num(percentile(solve, 0.99))},
          {"plan_median_s", num(percentile(total, 0.5))},
          {"plan_p99_s", num(percentile(total, 0.99))},
          {"mean_iterations", steps.empty() ? json(nullptr) : json(iters / static_cast<double>(steps.size()))},
          {"distance_m", dist}};
}

void copy_dir(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
}

/// The settings as the run uses them: read and checked before anything runs, with every
/// configuration's initial ROM.
struct CompareBasesInput {
  json base_mo;  ///< the base model optimization's settings, with their defaults
  json planner;  ///< the planner timing run's settings, with their defaults
  std::shared_ptr<const robot::Robot> robot;
  std::vector<Configuration> configs;
};

CompareBasesInput read_compare_bases(const experiment::Experiment& exp) {
  const std::string at = exp.file + ":/settings";
  CompareBasesInput in;
  // The base model optimization's settings, validated as that study validates them.
  std::vector<Issue> issues;
  json& base_mo = in.base_mo;
  base_mo = plugin::validate_options(model_optimization_settings(), exp.settings["model_optimization"],
                                          at + "/model_optimization", false, issues);
  if (!issues.empty()) throw InputError(issues);
  json& ps = in.planner;
  ps = exp.settings["planner"];
  {
    const json defaults = {{"enabled", true}, {"duration", 2.0}, {"tick", 0.05}, {"vx", 0.4},
                           {"turning_rate", 0.0}, {"com_height", 0.9}, {"plant", "rom"},
                           {"options", json::object()}};
    for (auto it = ps.begin(); it != ps.end(); ++it)
      if (!defaults.contains(it.key()))
        throw InputError(at + "/planner/" + it.key(), "unknown (known: enabled, duration, tick, vx, turning_rate, com_height, plant, options)");
    for (auto it = defaults.begin(); it != defaults.end(); ++it) {
      if (!ps.contains(it.key())) ps[it.key()] = *it;
      const bool ok = it->is_boolean()  ? ps[it.key()].is_boolean()
                      : it->is_object() ? ps[it.key()].is_object()
                      : it->is_string() ? ps[it.key()].is_string()
                                        : ps[it.key()].is_number();
      if (!ok) throw InputError(at + "/planner/" + it.key(), std::string("must be ") + it->type_name());
    }
    if (ps["plant"] != "rom" && ps["plant"] != "lip")
      throw InputError(at + "/planner/plant", "must be \"rom\" (the ROM itself walks) or \"lip\" (the LIP walks)");
    if (!(ps["duration"].get<double>() > 0 && ps["duration"].get<double>() <= 600))
      throw InputError(at + "/planner/duration", "must be within (0, 600] s");
    if (!(ps["tick"].get<double>() > 0 && ps["tick"].get<double>() <= ps["duration"].get<double>()))
      throw InputError(at + "/planner/tick", "must be > 0 s and at most the duration");
    for (const auto& [key, range] : {std::pair{"vx", physical_range::kSpeed}, std::pair{"turning_rate", physical_range::kTurningRate},
                                     std::pair{"com_height", physical_range::kPelvisHeight}})
      if (!range.contains(ps[key].get<double>())) throw InputError(at + "/planner/" + key, range.describe());
    control::RomPlannerOptions::from_json(ps["options"], at + "/planner/options");  // fail before running
  }

  in.robot = exp.create<robot::Robot>("robot");
  const robot::Robot& robot = *in.robot;
  const json& cj = exp.settings["configurations"];
  if (!cj.is_array() || cj.empty()) throw InputError(at + "/configurations", "give at least one configuration");
  std::vector<Configuration>& configs = in.configs;
  std::set<std::string> names;
  for (std::size_t i = 0; i < cj.size(); ++i) {
    const std::string ci = at + "/configurations/" + std::to_string(i);
    const json& c = cj[i];
    if (!c.is_object()) throw InputError(ci, "must be an object {\"name\", \"lip\", \"embedding_basis\", \"dynamics_basis\"}");
    for (auto it = c.begin(); it != c.end(); ++it)
      if (it.key() != "name" && it.key() != "lip" && it.key() != "embedding_basis" && it.key() != "dynamics_basis")
        throw InputError(ci + "/" + it.key(), "unknown (known: name, lip, embedding_basis, dynamics_basis)");
    if (!c.contains("name") || !c["name"].is_string() ||
        !std::regex_match(c["name"].get<std::string>(), std::regex("[A-Za-z0-9_.-]+")))
      throw InputError(ci + "/name", "give a name of letters, digits, '_', '-', '.' (it names the subfolder)");
    const std::string name = c["name"].get<std::string>();
    if (!names.insert(name).second) throw InputError(ci + "/name", "'" + name + "' is used twice");
    json lip = base_mo["lip"].is_object() ? base_mo["lip"] : json::object();
    if (c.contains("lip")) {
      if (!c["lip"].is_object()) throw InputError(ci + "/lip", "must be an object");
      for (auto it = c["lip"].begin(); it != c["lip"].end(); ++it) lip[it.key()] = *it;
    }
    std::string eb = "monomial", db = "monomial";
    for (const char* k : {"embedding_basis", "dynamics_basis"})
      if (c.contains(k)) {
        if (!c[k].is_string()) throw InputError(ci + "/" + k, "must be a basis plugin name (monomial, trigonometric)");
        (std::string(k) == "embedding_basis" ? eb : db) = c[k].get<std::string>();
      }
    const trajopt::LipRomConfig cfg = trajopt::LipRomConfig::from_json(lip, ci + "/lip");
    rom::Rom r = lip_rom_with_bases(robot, cfg, eb, db, ci + "/embedding_basis", ci + "/dynamics_basis");
    configs.push_back({name, lip, eb, db, std::move(r)});
  }
  return in;
}

/// The model_optimization experiment of configuration `c`.
experiment::Experiment configuration_experiment(const experiment::Experiment& exp, const json& base_mo,
                                                const Configuration& c) {
  experiment::Experiment sub = exp;
  sub.study = "model_optimization";
  sub.file = exp.file + " (configuration " + c.name + ")";
  sub.settings = base_mo;
  sub.settings["lip"] = c.lip;
  sub.settings["plot"] = exp.settings["plot"].get<bool>() && base_mo["plot"].get<bool>();
  sub.raw = {{"study", "model_optimization"},
             {"description", "compare_bases configuration '" + c.name + "' of " + exp.file +
                                 " (embedding extra features: " + c.embedding_basis + ", dynamics extra features: " +
                                 c.dynamics_basis + ")"},
             {"robot", exp.raw.value("robot", json())},
             {"solver", exp.raw.value("solver", json())},
             {"settings", sub.settings}};
  if (exp.raw.contains("executor")) sub.raw["executor"] = exp.raw["executor"];
  return sub;
}

/// The mean normalized cost of every iteration of a model optimization's history (NaN where none).
std::vector<double> history_costs(const json& history) {
  std::vector<double> costs;
  for (const auto& r : history) costs.push_back(get(r["mean_normalized_cost"]));
  return costs;
}

/// A configuration's row of the table from its model optimization's result: its bases and
/// sizes, the costs (first, last, best, per iteration), the last (up to) 10 iterations' mean cost
/// and their mean ratio to the first configuration's at the same iterations (the same tasks:
/// every configuration draws the same samples, so the ratio cancels most of the sampling noise
/// of small N), the time per iteration, the failures and the planner timing.
json configuration_row(const Configuration& c, const json& sub_result, double wall, const std::vector<double>& costs,
                       const std::vector<double>& first_costs, json planner) {
  const json& h = sub_result["history"];
  double best = kNaN, sec = 0;
  int failures = 0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    if (std::isfinite(costs[k]) && !(best <= costs[k])) best = costs[k];
    sec += get(h[k]["wall_seconds"]);
    failures += static_cast<int>(h[k]["failures"].size());
  }
  const int tail = static_cast<int>(std::min<std::size_t>(10, costs.size()));
  double tail_sum = 0, ratio_sum = 0;
  int tail_n = 0, ratio_n = 0;
  for (std::size_t k = costs.size() - tail; k < costs.size(); ++k) {
    if (!std::isfinite(costs[k])) continue;
    tail_sum += costs[k];
    ++tail_n;
    if (k < first_costs.size() && std::isfinite(first_costs[k]) && first_costs[k] > 0) {
      ratio_sum += costs[k] / first_costs[k];
      ++ratio_n;
    }
  }
  const double tail_cost = tail_n > 0 ? tail_sum / tail_n : kNaN;
  const double tail_ratio = ratio_n > 0 ? ratio_sum / ratio_n : kNaN;
  const double first = get(sub_result["first_mean_normalized_cost"]), last = get(sub_result["last_mean_normalized_cost"]);
  const double per_iter = h.empty() ? kNaN : sec / static_cast<double>(h.size());
  const trajopt::LipRomConfig cfg = trajopt::LipRomConfig::from_json(c.lip, "");
  return {{"name", c.name},
          {"embedding_basis", c.embedding_basis},
          {"dynamics_basis", c.dynamics_basis},
          {"embedding_order", cfg.embedding_order},
          {"dynamics_order", cfg.dynamics_order},
          {"trainable", rom::to_string(cfg.trainable)},
          {"n_theta", c.rom.n_theta()},
          {"n_phi_e", c.rom.n_phi_e()},
          {"n_phi_d", c.rom.n_phi_d()},
          {"n_y", c.rom.n_y()},
          {"iterations_done", sub_result["iterations_done"]},
          {"first_cost", num(first)},
          {"final_cost", num(last)},
          {"best_cost", num(best)},
          {"costs", costs_json(costs)},
          {"tail_iterations", tail},
          {"tail_cost", num(tail_cost)},
          {"tail_ratio_to_first", num(tail_ratio)},
          {"reduction_percent", num(100.0 * (1.0 - last / first))},
          {"seconds_per_iteration", num(per_iter)},
          {"wall_seconds", wall},
          {"failures", failures},
          {"planner", std::move(planner)},
          {"result", c.name + "/result.json"}};
}

/// The row as a line of compare_bases.csv (the header in the study's run).
std::string csv_row(const json& row) {
  const json& planner = row["planner"];
  const bool pa = planner["available"].get<bool>();
  std::ostringstream csv;
  csv << csv_text(row["name"].get<std::string>()) << "," << row["embedding_basis"].get<std::string>() << ","
      << row["dynamics_basis"].get<std::string>() << "," << row["embedding_order"].get<int>() << ","
      << row["dynamics_order"].get<int>() << "," << row["trainable"].get<std::string>() << "," << row["n_theta"].get<int>()
      << "," << row["n_phi_e"].get<int>() << "," << row["n_phi_d"].get<int>() << "," << row["iterations_done"].get<int>()
      << "," << csv_number(get(row["first_cost"])) << "," << csv_number(get(row["final_cost"])) << ","
      << csv_number(get(row["best_cost"])) << "," << csv_number(get(row["reduction_percent"])) << ","
      << csv_number(get(row["seconds_per_iteration"])) << "," << csv_number(get(row["wall_seconds"])) << ","
      << row["failures"].get<int>() << "," << (pa ? csv_number(1e3 * get(planner["solve_median_s"])) : "") << ","
      << (pa ? csv_number(1e3 * get(planner["solve_p99_s"])) : "") << ","
      << (pa ? std::to_string(planner["failures"].get<int>()) : "") << ","
      << csv_text(pa ? std::string("") : planner["reason"].get<std::string>()) << "," << row["tail_iterations"].get<int>()
      << "," << csv_number(get(row["tail_cost"])) << "," << csv_number(get(row["tail_ratio_to_first"])) << "\n";
  return csv.str();
}

}  // namespace

StudySpec compare_bases_study() {
  using plugin::OptionType;
  StudySpec s;
  s.name = "compare_bases";
  s.description = "model optimization with several basis configurations on the same tasks and seed: a table of cost, "
                  "iterations, time and planner solve time";
  s.sections = {{"robot", "robot", true, "the robot that walks"},
                {"solver", "nlp_solver", true, "the NLP solver of the inner trajectory optimizations (e.g. ipopt)"},
                {"executor", "executor", false, "where each iteration's N inner solves run (as model_optimization)"}};
  s.settings = {
      {"model_optimization", OptionType::kObject, json::object(),
       "the model optimization every configuration runs: the settings of the model_optimization study (its `lip` is "
       "the default of the configurations')"},
      {"configurations", OptionType::kArray, nullptr,
       "[{\"name\", \"lip\": {embedding_order, dynamics_order, trainable}, \"embedding_basis\": \"monomial\" | "
       "\"trigonometric\" | another basis plugin, \"dynamics_basis\": ...}, ...]: the initial ROMs"},
      {"planner", OptionType::kObject, json::object(),
       "the planner timing run: {\"enabled\": true, \"duration\": 2.0, \"tick\": 0.05, \"vx\": 0.4, \"turning_rate\": 0, "
       "\"com_height\": 0.9, \"plant\": \"rom\" | \"lip\", \"options\": {RomPlannerOptions}}"},
      {"plot", OptionType::kBool, true, "draw compare_bases.png"},
  };
  s.check = [](const experiment::Experiment& exp) {
    const CompareBasesInput in = read_compare_bases(exp);
    for (const Configuration& c : in.configs) check_model_optimization(configuration_experiment(exp, in.base_mo, c), &c.rom);
  };
  s.run = [](const experiment::Experiment& exp, io::ResultDir& out, const RunContext& ctx) -> int {
    const std::string at = exp.file + ":/settings";
    const std::shared_ptr<exec::Executor> executor = ctx.executor ? ctx.executor : create_executor(exp);
    const bool root = executor->is_root();
    const bool quiet = ctx.quiet || !root;

    CompareBasesInput in = read_compare_bases(exp);
    const json& base_mo = in.base_mo;
    const json& ps = in.planner;
    const std::shared_ptr<const robot::Robot> robot = in.robot;
    std::vector<Configuration>& configs = in.configs;

    // Each configuration's model optimization: into <out>.checkpoint/<name> (a stable place, so
    // a killed run resumes), then copied into the result.
    const fs::path stable = fs::absolute(out.out()).string() + ".checkpoint";
    if (root) fs::create_directories(stable);
    json rows = json::array();
    std::ostringstream csv;
    csv << "name,embedding_basis,dynamics_basis,embedding_order,dynamics_order,trainable,n_theta,n_phi_e,n_phi_d,"
           "iterations_done,first_cost,final_cost,best_cost,reduction_percent,seconds_per_iteration,wall_seconds,"
           "failures,planner_solve_median_ms,planner_solve_p99_ms,planner_failures,planner_note,tail_iterations,tail_cost,"
           "tail_ratio_to_first\n";
    std::vector<double> first_costs;  // the first configuration's mean normalized cost per iteration
    for (std::size_t i = 0; i < configs.size(); ++i) {
      Configuration& c = configs[i];
      const experiment::Experiment sub = configuration_experiment(exp, base_mo, c);
      RunContext sc;
      sc.quiet = ctx.quiet;
      sc.executor = executor;
      if (!ctx.resume_dir.empty()) {
        for (const fs::path& cand : {fs::path(ctx.resume_dir) / c.name, fs::path(ctx.resume_dir + ".checkpoint") / c.name})
          if (fs::exists(cand / "checkpoint.json") || fs::exists(cand.string() + ".checkpoint/checkpoint.json")) {
            sc.resume_dir = cand.string();
            break;
          }
      }
      if (!quiet)
        std::cerr << "compare_bases: configuration " << (i + 1) << "/" << configs.size() << " '" << c.name << "' ("
                  << c.rom.n_theta() << " parameters)" << (sc.resume_dir.empty() ? "" : ", resuming") << "\n";
      const auto t0 = std::chrono::steady_clock::now();
      json sub_result;
      {
        io::ResultDir sd((stable / c.name).string());
        sd.write_text("experiment.json", sub.raw.dump(2) + "\n");
        const int code = run_model_optimization(sub, sd, sc, &c.rom);
        if (code != 0) throw StudyError("configuration '" + c.name + "': model_optimization exited " + std::to_string(code));
        if (root) {
          sub_result = io::read_json_file(sd.path("result.json"));
          sd.commit();
        }
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!root) continue;
      copy_dir(stable / c.name, fs::path(out.dir()) / c.name);

      const std::vector<double> costs = history_costs(sub_result["history"]);
      if (i == 0) first_costs = costs;
      rom::Rom trained = rom::Rom::load((fs::path(out.dir()) / c.name / "rom.json").string());
      json planner = {{"available", false}, {"reason", "n/a: disabled (settings.planner.enabled)"}};
      if (ps["enabled"].get<bool>()) {
        if (!quiet) std::cerr << "compare_bases: planner timing with '" << c.name << "'\n";
        planner = planner_times(trained, ps, at + "/planner");
      }
      const json row = configuration_row(c, sub_result, wall, costs, first_costs, std::move(planner));
      csv << csv_row(row);
      rows.push_back(row);
    }
    if (!root) return 0;
    out.write_text("compare_bases.csv", csv.str());
    json mo = base_mo;
    out.write_json("result.json", {{"schema", "romopt.compare_bases/1"},
                                   {"robot", robot->spec().name},
                                   {"model_optimization", mo},
                                   {"planner", ps},
                                   {"configurations", rows}});
    if (exp.settings["plot"].get<bool>())
      io::run_plot("compare_bases.py", {out.path("result.json"), out.path("compare_bases.png")});
    std::error_code ec;
    fs::remove_all(stable, ec);  // the result (committed next) holds every configuration now
    return 0;
  };
  return s;
}

}  // namespace romopt::study
